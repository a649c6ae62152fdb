// Link model: loss, bandwidth queueing, delay draw, order clamp, duplication.
#include "teleop/delay/link_model.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::delay {

namespace {
constexpr double kNsPerS = 1e9;
std::int64_t to_ns(double s) noexcept { return static_cast<std::int64_t>(std::llround(s * kNsPerS)); }
}  // namespace

double expected_mean_delay_s(const LinkProfile& p) noexcept {
  const auto& j = p.jitter;
  switch (j.kind) {
    case JitterKind::kUniform:
      return p.delay_s + 0.5 * (j.min_s + j.max_s);
    case JitterKind::kPareto:
      return p.delay_s + (j.shape > 1.0 ? j.scale_s / (j.shape - 1.0) : INFINITY);
    case JitterKind::kNormal:
    case JitterKind::kNone:
      break;
  }
  return p.delay_s;  // normal: mean 0 (clipping at zero total delay ignored)
}

double expected_loss_rate(const LossConfig& l) noexcept {
  switch (l.kind) {
    case LossKind::kIid:
      return l.p;
    case LossKind::kGilbertElliott: {
      const double denom = l.p_good_bad + l.p_bad_good;
      if (denom <= 0.0) return l.loss_good;
      const double pi_bad = l.p_good_bad / denom;  // stationary P(bad)
      return (1.0 - pi_bad) * l.loss_good + pi_bad * l.loss_bad;
    }
    case LossKind::kNone:
      break;
  }
  return 0.0;
}

LinkModel::LinkModel(const LinkProfile& profile) : p_(profile), rng_(profile.seed) {
  tokens_ = p_.bandwidth.bucket_bytes;
}

bool LinkModel::draw_loss() noexcept {
  const auto& l = p_.loss;
  switch (l.kind) {
    case LossKind::kIid:
      return rng_.bernoulli(l.p);
    case LossKind::kGilbertElliott:
      // State transition first, then loss drawn in the new state (standard GE chain).
      bad_ = bad_ ? !rng_.bernoulli(l.p_bad_good) : rng_.bernoulli(l.p_good_bad);
      return rng_.bernoulli(bad_ ? l.loss_bad : l.loss_good);
    case LossKind::kNone:
      break;
  }
  return false;
}

double LinkModel::draw_jitter_s() noexcept {
  const auto& j = p_.jitter;
  if (j.kind == JitterKind::kNone) return 0.0;
  // Latent AR(1) with unit stationary variance; the marginal comes from the copula below.
  const double eps = rng_.normal();
  if (!latent_init_ || j.correlation <= 0.0) {
    latent_ = eps;
    latent_init_ = true;
  } else {
    const double rho = std::min(j.correlation, 0.999999);
    latent_ = rho * latent_ + std::sqrt(1.0 - rho * rho) * eps;
  }
  double x = 0.0;
  switch (j.kind) {
    case JitterKind::kNormal:
      x = j.sigma_s * latent_;
      break;
    case JitterKind::kUniform:
      x = j.min_s + (j.max_s - j.min_s) * normal_cdf(latent_);
      break;
    case JitterKind::kPareto: {
      const double u = std::clamp(normal_cdf(latent_), 0.0, 1.0 - 1e-16);
      x = j.scale_s * (std::pow(1.0 - u, -1.0 / j.shape) - 1.0);
      break;
    }
    case JitterKind::kNone:
      break;
  }
  if (j.clip_s > 0.0) x = std::min(x, j.clip_s);
  return x;
}

double LinkModel::draw_delay_s(bool& trace_lost) noexcept {
  trace_lost = false;
  const auto& tr = p_.trace.delay_s;
  if (!tr.empty()) {
    std::size_t i = trace_pos_;
    if (i >= tr.size()) i = p_.trace.loop ? i % tr.size() : tr.size() - 1;
    ++trace_pos_;
    if (p_.trace.loop && trace_pos_ >= tr.size()) trace_pos_ = 0;
    if (tr[i] < 0.0) {
      trace_lost = true;
      return 0.0;
    }
    return tr[i];
  }
  return std::max(0.0, p_.delay_s + draw_jitter_s());
}

Verdict LinkModel::on_send(std::int64_t send_ns, std::size_t bytes) noexcept {
  Verdict v;
  // Sender-side queue: token bucket, FIFO (a sample never departs before the previous one).
  std::int64_t depart_ns = send_ns;
  const auto& bw = p_.bandwidth;
  if (bw.rate_bytes_per_s > 0.0) {
    if (!bucket_init_) {
      bucket_t_ns_ = send_ns;
      bucket_init_ = true;
    }
    const std::int64_t t0 = std::max(send_ns, bucket_t_ns_);
    const double avail = std::min(bw.bucket_bytes, tokens_ + bw.rate_bytes_per_s * (t0 - bucket_t_ns_) / kNsPerS);
    const double need = static_cast<double>(bytes);
    std::int64_t dep = t0;
    double left = avail - need;
    if (left < 0.0) {
      dep = t0 + to_ns(-left / bw.rate_bytes_per_s);
      left = 0.0;
    }
    if (static_cast<double>(dep - send_ns) / kNsPerS > bw.queue_limit_s) {
      v.fate = Fate::kQueueDrop;
      return v;
    }
    tokens_ = left;
    bucket_t_ns_ = dep;
    depart_ns = dep;
  }
  const bool lost_on_wire = draw_loss();
  bool trace_lost = false;
  const double d = draw_delay_s(trace_lost);
  if (lost_on_wire || trace_lost) {
    v.fate = Fate::kLost;
    return v;
  }
  v.sampled_delay_ns = (depart_ns - send_ns) + to_ns(d);
  std::int64_t rel = send_ns + v.sampled_delay_ns;
  if (!p_.allow_reorder && rel < last_release_ns_) {
    rel = last_release_ns_;
    v.order_clamped = true;
  }
  v.release_ns[0] = rel;
  v.copies = 1;
  if (p_.duplicate_p > 0.0 && rng_.bernoulli(p_.duplicate_p)) {
    v.copies = 2;
    v.release_ns[1] = rel + to_ns(p_.duplicate_gap_s);
  }
  if (!p_.allow_reorder) last_release_ns_ = v.release_ns[v.copies - 1];
  return v;
}

}  // namespace teleop::delay
