// The premises of Theorem 4.1 a node can check online: each measured one-way delay within
// its bound (T_i <= Tbar_i) and lambda Tbar < 1. A delay is measured from the sender's
// stamp mapped to the local clock, so it is known only to +- the clock-offset uncertainty:
// "definite" when even the most favourable reading exceeds the bound, "possible" otherwise.
#pragma once

#include <cstdint>

#include "teleop/monitor/rtsbt_params.hpp"
#include "teleop/monitor/storage_terms.hpp"

namespace teleop::monitor {

enum class PremiseState : std::uint8_t { kHolds, kPossiblyViolated, kViolated };

struct PreconditionCounters {
  std::uint64_t delay_samples = 0;
  std::uint64_t delay_violations = 0;  // definite
  std::uint64_t delay_possible = 0;    // within the clock uncertainty of the bound
  std::uint64_t gain_violations = 0;   // ticks with lambda Tbar >= 1
  double max_delay_s[2] = {0.0, 0.0};  // [leader->follower (T_r), follower->leader (T_s)]
  double max_lambda_tbar = 0.0;
};

class PreconditionCheck {
 public:
  explicit PreconditionCheck(const RtsbtParams& p) : p_(p) {}
  void set_params(const RtsbtParams& p) noexcept { p_ = p; }

  // One measured delay of the state sent by `sender` (its direction's bound applies).
  PremiseState push_delay(Side sender, double delay_s, double uncertainty_s = 0.0) noexcept {
    ++c_.delay_samples;
    const int dir = sender == Side::kLeader ? 0 : 1;
    const double bound = sender == Side::kLeader ? p_.tbar_r : p_.tbar_s;
    if (delay_s > c_.max_delay_s[dir]) c_.max_delay_s[dir] = delay_s;
    if (delay_s - uncertainty_s > bound) {
      ++c_.delay_violations;
      return PremiseState::kViolated;
    }
    if (delay_s + uncertainty_s > bound) {
      ++c_.delay_possible;
      return PremiseState::kPossiblyViolated;
    }
    return PremiseState::kHolds;
  }

  // lambda Tbar < 1 with the parameters in force (call each tick or when they change).
  [[nodiscard]] bool gains_ok() noexcept {
    const double lt = p_.lambda * p_.tbar();
    if (lt > c_.max_lambda_tbar) c_.max_lambda_tbar = lt;
    if (lt >= 1.0) {
      ++c_.gain_violations;
      return false;
    }
    return true;
  }

  [[nodiscard]] const PreconditionCounters& counters() const noexcept { return c_; }

 private:
  RtsbtParams p_;
  PreconditionCounters c_;
};

}  // namespace teleop::monitor
