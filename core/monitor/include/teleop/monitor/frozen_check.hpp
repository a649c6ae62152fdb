// A measurement that stopped following the robot: the measured q bitwise unchanged for
// frozen_s while the reference moved the side's error e by more than reference_moved_m. A
// moving arm's estimate never repeats bit for bit (a simulated plant integrates, MoCap adds
// noise); a stream that froze (estimator holding its last frame, a stuck driver) does, and
// then the law pushes an arm it no longer sees. The storage checks notice only through the
// peer, and their verdict then calls for a hold by reference, which a frozen measurement makes
// worse (measured: teleop_monitor_eval's mocap_frozen, 5 of 5 supervised runs diverged).
// Between MoCap frames the estimate is held for one frame period (<= 10 ms at 100 Hz): far
// below the default 0.1 s. A resting arm (e constant) is never flagged. O(1), no allocation.
#pragma once

#include <algorithm>
#include <cstdint>

#include "teleop/model/types.hpp"

namespace teleop::monitor {

struct FrozenConfig {
  bool enabled = true;
  double frozen_s = 0.1;             // q bitwise unchanged this long ...
  double reference_moved_m = 0.005;  // ... while e moved this far (task space, m)
};

struct FrozenCounters {
  std::uint64_t ticks = 0;        // ticks checked (with a measured q)
  std::uint64_t episodes = 0;     // times the measurement was declared frozen
  double longest_frozen_s = 0.0;  // longest run of bitwise-equal q seen, moving reference or not
};

class FrozenMeasurementCheck {
 public:
  explicit FrozenMeasurementCheck(const FrozenConfig& cfg) : cfg_(cfg) {}

  // The measured q and the error e of this tick. Returns true while the measurement is frozen.
  bool push(const model::VecQ& q, const model::VecX& e, double dt) noexcept {
    if (!cfg_.enabled || q.size() == 0) return false;
    ++c_.ticks;
    if (!have_ || q.size() != q_prev_.size() || q != q_prev_) {
      q_prev_ = q;
      e_start_ = e;
      have_ = true;
      frozen_s_ = 0.0;
      moved_ = 0.0;
      active_ = false;
      return false;
    }
    frozen_s_ += dt;
    c_.longest_frozen_s = std::max(c_.longest_frozen_s, frozen_s_);
    if (e.size() == e_start_.size()) moved_ = std::max(moved_, (e - e_start_).norm());
    if (!active_ && frozen_s_ >= cfg_.frozen_s && moved_ >= cfg_.reference_moved_m) {
      active_ = true;
      ++c_.episodes;
    }
    return active_;
  }

  // The reference source switched (the node's gate went to hold or resync): e jumps by the
  // switch, not because a reference moved while the arm stood still, so the run of bitwise-equal
  // q is measured against the new e from here. A frozen stream under a moving reference after
  // the switch (a resync ramp) is still caught; one under a hold's fixed reference is harmless.
  // Measured before: a 0.3 s MoCap dropout held the rig (the estimate stale) and, when that
  // hold's switch moved e by the sync error (> 5 mm) 95 ms into the frozen estimate, the check
  // latched a fault (1 of 4 runs of HardwareInTheLoopFaults.MocapDrop... on 2026-12-25).
  void reference_switched() noexcept {
    have_ = false;
    active_ = false;
  }
  [[nodiscard]] bool active() const noexcept { return active_; }
  [[nodiscard]] const FrozenCounters& counters() const noexcept { return c_; }

 private:
  FrozenConfig cfg_;
  FrozenCounters c_;
  model::VecQ q_prev_;
  model::VecX e_start_;
  bool have_ = false, active_ = false;
  double frozen_s_ = 0.0, moved_ = 0.0;
};

}  // namespace teleop::monitor
