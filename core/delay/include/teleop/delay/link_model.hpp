// The stateful model of one link direction: for each sample sent, decides whether it is
// lost, when it (and a possible duplicate) is released, seeded and deterministic. O(1),
// no allocation per sample; the trace, if any, was loaded at start-up.
#pragma once

#include <cstdint>

#include "teleop/delay/link_profile.hpp"
#include "teleop/delay/rng.hpp"

namespace teleop::delay {

enum class Fate : std::uint8_t { kDelivered, kLost, kQueueDrop };

struct Verdict {
  Fate fate = Fate::kDelivered;
  int copies = 0;  // 1 or 2 when delivered (2: duplicated)
  std::int64_t release_ns[2] = {0, 0};
  std::int64_t sampled_delay_ns = 0;  // delay drawn before order clamping (what the model asked for)
  bool order_clamped = false;         // release was pushed later to keep send order
};

class LinkModel {
 public:
  explicit LinkModel(const LinkProfile& profile);

  // One sample of `bytes` sent at send_ns (sender clock of the link). Call in send order.
  [[nodiscard]] Verdict on_send(std::int64_t send_ns, std::size_t bytes = 0) noexcept;

  [[nodiscard]] const LinkProfile& profile() const noexcept { return p_; }
  [[nodiscard]] bool in_bad_state() const noexcept { return bad_; }

 private:
  [[nodiscard]] bool draw_loss() noexcept;
  [[nodiscard]] double draw_jitter_s() noexcept;
  [[nodiscard]] double draw_delay_s(bool& trace_lost) noexcept;

  LinkProfile p_;
  Rng rng_;
  double latent_ = 0.0;  // AR(1) state of the jitter copula
  bool latent_init_ = false;
  bool bad_ = false;  // Gilbert-Elliott state
  std::size_t trace_pos_ = 0;
  double tokens_ = 0.0;  // token bucket, bytes
  std::int64_t bucket_t_ns_ = 0;
  bool bucket_init_ = false;
  std::int64_t last_release_ns_ = INT64_MIN;
};

}  // namespace teleop::delay
