// Typed configuration of one direction of a link ("link profile"): how long samples
// take, which are lost or duplicated, whether order is kept, how many bytes per second
// pass. Parsed once at start-up (profile_yaml.hpp); the models only read it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace teleop::delay {

enum class JitterKind { kNone, kUniform, kNormal, kPareto };
enum class LossKind { kNone, kIid, kGilbertElliott };

struct JitterConfig {
  JitterKind kind = JitterKind::kNone;
  double min_s = 0.0;    // uniform: lower edge of the added jitter
  double max_s = 0.0;    // uniform: upper edge
  double sigma_s = 0.0;  // normal: standard deviation (mean 0; total delay clipped at 0)
  double scale_s = 0.0;  // Pareto (Lomax): jitter = scale ((1-u)^(-1/shape) - 1), mean scale/(shape-1)
  double shape = 3.0;    // Pareto tail index alpha
  // AR(1) coefficient of the latent standard normal (Gaussian copula): the marginal
  // distribution stays exactly the configured one for any correlation in [0, 1).
  double correlation = 0.0;
  double clip_s = 0.0;  // > 0: jitter never exceeds this (keeps a bound for tests/premises)
};

struct LossConfig {
  LossKind kind = LossKind::kNone;
  double p = 0.0;           // iid loss probability
  double p_good_bad = 0.0;  // Gilbert-Elliott: P(good -> bad) per sample
  double p_bad_good = 1.0;  // P(bad -> good) per sample
  double loss_good = 0.0;   // loss probability in the good state
  double loss_bad = 1.0;    // loss probability in the bad state
};

struct TraceConfig {
  std::string path;             // empty: no trace
  bool loop = true;             // wrap at the end (false: hold the last value)
  std::vector<double> delay_s;  // per-sample delays, < 0 marks a lost sample (filled by the loader)
};

struct BandwidthConfig {
  double rate_bytes_per_s = 0.0;  // 0: unlimited
  double bucket_bytes = 0.0;      // burst size (>= largest sample)
  double queue_limit_s = 1.0;     // a sample that would wait longer is dropped (tail drop)
};

// One direction (e.g. leader -> follower) of one topic.
struct LinkProfile {
  double delay_s = 0.0;  // constant base delay
  JitterConfig jitter;
  TraceConfig trace;  // if set, replaces delay_s + jitter
  LossConfig loss;
  double duplicate_p = 0.0;      // probability that a delivered sample arrives twice
  double duplicate_gap_s = 0.0;  // the copy arrives this much after the original
  bool allow_reorder = false;    // false: release times are clamped to keep send order
  BandwidthConfig bandwidth;
  std::uint64_t seed = 1;
};

// Expected mean of the delivered delay of the base+jitter part (no trace, no clamping).
[[nodiscard]] double expected_mean_delay_s(const LinkProfile& p) noexcept;
// Stationary loss probability of the configured loss process.
[[nodiscard]] double expected_loss_rate(const LossConfig& l) noexcept;

}  // namespace teleop::delay
