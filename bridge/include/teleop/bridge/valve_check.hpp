// Host-side plausibility of the valves from the board's telemetry: a 3/2 valve that the board
// does not drive exhausts its compartment, one it drives fills it, and its pressure follows its
// duty. A compartment that stays pressurised while undriven (stuck open), stays empty while
// driven hard (stuck closed, or a burst line), or whose pressure stays put while its duty moves
// (stuck where it was) for longer than the pneumatics can explain is a stuck valve. The board
// cannot see this (it has no valve feedback and trusts its own outputs); its pressures can.
// update() neither allocates nor throws.
#pragma once

#include <array>
#include <cstdint>

#include "teleop/bridge/pneumatic_link.hpp"

namespace teleop::bridge {

struct ValveCheckConfig {
  // Undriven but above this pressure -> stuck open. 6 % of the 20 psi (137.9 kPa) supply; an
  // exhausting compartment falls below it within ~3 time constants of the 0.08 s fill lag, and
  // the rig's smallest working duty (~0.05, 18 kPa) is above it.
  double open_kpa{8.0};
  // Driven at least driven_duty but below closed_kpa -> stuck closed. At duty 0.3 the emulated
  // valve's steady pressure is ~79 kPa (docs/hil.md: saturating valve curve).
  double driven_duty{0.3};
  double closed_kpa{5.0};
  // How long either condition must hold without a break: dead time (0.02 s) plus six time
  // constants of the fill/exhaust lag (0.08 s), so an honest valve always clears it.
  double window_s{0.5};
  // Stuck where it was: over kFrozenSpan consecutive windows of frozen_window_s (2 s), the
  // compartment is driven throughout at duties in (0, frozen_max_duty], the mean duty of the last
  // window differs from the first's by at least frozen_duty_step, and the mean pressure by less
  // than frozen_kpa while above open_kpa (the valve is demonstrably passing air: a real solenoid
  // below its minimum pulse width passes none, and that dead zone must not look stuck). Below 50 % duty the valve
  // curve's slope is >= 107 kPa per unit duty (the emulated one: p/p_s = (1 - e^{-2.5 u}) / (1 - e^{-2.5})), so an
  // honest valve moves >= 1 kPa for 0.01; means over 0.5 s average out the torque noise the pressure lag would filter.
  double frozen_window_s{0.5};
  double frozen_max_duty{0.5};
  double frozen_duty_step{0.01};
  double frozen_kpa{0.5};
};

enum class ValveFault : std::uint8_t { kNone, kStuckOpen, kStuckClosed, kStuckFrozen };
[[nodiscard]] const char* to_string(ValveFault f) noexcept;

class ValveCheck {
 public:
  explicit ValveCheck(ValveCheckConfig cfg = {}) : cfg_(cfg) {}

  // One TELEMETRY frame (call once per new frame; t_s: its receive time, seconds). Latches the
  // first fault found; later frames do not clear it.
  void update(const LinkTelemetry& t, double t_s) noexcept;

  [[nodiscard]] ValveFault fault() const noexcept { return fault_; }
  [[nodiscard]] int segment() const noexcept { return segment_; }
  [[nodiscard]] int compartment() const noexcept { return compartment_; }       // 0 = A, 1 = B
  [[nodiscard]] double pressure_kpa() const noexcept { return pressure_kpa_; }  // at detection
  [[nodiscard]] double duty() const noexcept { return duty_; }                  // applied, signed, at detection
  [[nodiscard]] double since_s() const noexcept { return since_s_; }            // how long it had held
  [[nodiscard]] double duty_moved() const noexcept { return duty_moved_; }      // kStuckFrozen: mean duty change

 private:
  ValveCheckConfig cfg_;
  std::array<double, 2 * TPU_MAX_SEGMENTS> open_since_{}, closed_since_{};
  std::array<bool, 2 * TPU_MAX_SEGMENTS> open_on_{}, closed_on_{};
  // kStuckFrozen: per channel, the sums of the current window and the last kFrozenSpan - 1.
  static constexpr int kFrozenSpan = 4;
  struct Window {
    double duty_sum = 0, p_sum = 0;
    int n = 0;
    bool driven = true;  // every sample in (0, frozen_max_duty]
  };
  std::array<Window, 2 * TPU_MAX_SEGMENTS> cur_{};
  std::array<std::array<Window, kFrozenSpan - 1>, 2 * TPU_MAX_SEGMENTS> past_{};  // oldest first
  std::array<int, 2 * TPU_MAX_SEGMENTS> n_past_{};
  double window_start_{-1};
  ValveFault fault_{ValveFault::kNone};
  int segment_{-1}, compartment_{-1};
  double pressure_kpa_{0}, duty_{0}, since_s_{0}, duty_moved_{0};
};

}  // namespace teleop::bridge
