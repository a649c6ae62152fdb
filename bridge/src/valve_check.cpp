#include "teleop/bridge/valve_check.hpp"

#include <cmath>

namespace teleop::bridge {

const char* to_string(ValveFault f) noexcept {
  switch (f) {
    case ValveFault::kNone:
      return "none";
    case ValveFault::kStuckOpen:
      return "stuck open";
    case ValveFault::kStuckClosed:
      return "stuck closed";
    case ValveFault::kStuckFrozen:
      return "stuck (pressure does not follow its duty)";
  }
  return "?";
}

void ValveCheck::update(const LinkTelemetry& t, double t_s) noexcept {
  if (!t.valid || fault_ != ValveFault::kNone) return;
  if (window_start_ < 0) window_start_ = t_s;
  const bool window_done = t_s - window_start_ >= cfg_.frozen_window_s;
  for (std::size_t seg = 0; seg < t.segments && seg < TPU_MAX_SEGMENTS; ++seg) {
    const double d = t.duty[seg];  // > 0 drives A, < 0 drives B; never both (the firmware's rule)
    for (std::size_t c = 0; c < 2; ++c) {
      const std::size_t ch = 2 * seg + c;
      const double drive = c == 0 ? d : -d;  // this compartment's duty, <= 0 when not driven
      const double p = t.pressure_kpa[ch];
      const bool open_now = drive <= 0 && p > cfg_.open_kpa;
      const bool closed_now = drive >= cfg_.driven_duty && p < cfg_.closed_kpa;
      if (open_now && !open_on_[ch]) open_since_[ch] = t_s;
      if (closed_now && !closed_on_[ch]) closed_since_[ch] = t_s;
      open_on_[ch] = open_now;
      closed_on_[ch] = closed_now;
      const double held = open_now ? t_s - open_since_[ch] : closed_now ? t_s - closed_since_[ch] : 0.0;
      if ((open_now || closed_now) && held >= cfg_.window_s) {
        fault_ = open_now ? ValveFault::kStuckOpen : ValveFault::kStuckClosed;
        segment_ = static_cast<int>(seg);
        compartment_ = static_cast<int>(c);
        pressure_kpa_ = p;
        duty_ = d;
        since_s_ = held;
        return;
      }
      Window& w = cur_[ch];
      w.duty_sum += drive;
      w.p_sum += p;
      ++w.n;
      w.driven = w.driven && drive > 0 && drive <= cfg_.frozen_max_duty;
      if (!window_done) continue;
      auto& past = past_[ch];
      if (n_past_[ch] == kFrozenSpan - 1 && w.n > 0) {
        bool driven = w.driven;
        for (const Window& q : past) driven = driven && q.driven && q.n > 0;
        const Window& first = past.front();
        const double du = driven ? w.duty_sum / w.n - first.duty_sum / first.n : 0.0;
        const double dp = driven ? w.p_sum / w.n - first.p_sum / first.n : 0.0;
        if (driven && std::abs(du) >= cfg_.frozen_duty_step && std::abs(dp) < cfg_.frozen_kpa &&
            w.p_sum / w.n > cfg_.open_kpa) {
          fault_ = ValveFault::kStuckFrozen;
          segment_ = static_cast<int>(seg);
          compartment_ = static_cast<int>(c);
          pressure_kpa_ = w.p_sum / w.n;
          duty_ = d;
          duty_moved_ = du;
          since_s_ = kFrozenSpan * cfg_.frozen_window_s;
          return;
        }
      }
      if (n_past_[ch] == kFrozenSpan - 1) {
        for (int k = 0; k + 1 < kFrozenSpan - 1; ++k)
          past[static_cast<std::size_t>(k)] = past[static_cast<std::size_t>(k) + 1];
        past.back() = w;
      } else {
        past[static_cast<std::size_t>(n_past_[ch]++)] = w;
      }
      w = Window{};
    }
  }
  if (window_done) window_start_ = t_s;
}

}  // namespace teleop::bridge
