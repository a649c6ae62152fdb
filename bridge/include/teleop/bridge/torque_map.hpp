// Torque -> PWM duty (2.6.1.3). Per compartment a third-order polynomial gives the steady
// torque a duty produces, tau = c0 + c1 u + c2 u^2 + c3 u^3 (fitted from step responses with
// tau = k theta_ss); the sign of the commanded torque selects the compartment (A for > 0,
// B for < 0) and the map inverts the polynomial. The inverse is built once as a table over
// the polynomial's monotone envelope, so it is monotonic, clamped to the calibrated duty
// range, and allocation-free at run time.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

namespace teleop::bridge {

struct CompartmentCalibration {
  std::array<double, 4> coefficients{0, 1, 0, 0};  // c0..c3, torque magnitude [Nm] vs duty [0, 1]
  double duty_min{0};                              // smallest duty that moves the segment (valve dead band edge)
  double duty_max{1};                              // largest calibrated / allowed duty
};

struct SegmentCalibration {
  CompartmentCalibration a;  // positive torque
  CompartmentCalibration b;  // negative torque (magnitudes)
};

struct Calibration {
  double stiffness{1.0};        // k [Nm/rad] used to turn curvature into torque (2.6.1.3: 1 Nm/rad)
  double torque_deadband{0.0};  // |tau| below this -> both compartments off
  std::vector<SegmentCalibration> segments;
};

// Throws std::runtime_error "<file>: <field>: <reason>" on any malformed field.
[[nodiscard]] Calibration load_calibration(const std::string& path);
void save_calibration(const std::string& path, const Calibration& c, const std::string& comment = {});

[[nodiscard]] double evaluate_polynomial(const std::array<double, 4>& c, double u) noexcept;

class TorqueToPwm {
 public:
  static constexpr int kTable = 257;
  explicit TorqueToPwm(const Calibration& c);  // throws if the calibration is unusable

  [[nodiscard]] int segments() const noexcept { return static_cast<int>(tables_.size()); }
  // Signed duty in [-duty_max_b, duty_max_a] for torque tau on segment i.
  [[nodiscard]] double duty(int segment, double tau) const noexcept;
  // Steady torque the calibration predicts for a signed duty (the monotone envelope).
  [[nodiscard]] double torque(int segment, double duty) const noexcept;
  // Largest torque magnitude each compartment can produce.
  [[nodiscard]] double max_torque(int segment, bool compartment_a) const noexcept;

 private:
  struct Table {
    double duty_min{0}, duty_max{1};
    double duty_at_max{1};             // first duty reaching the largest torque (a fit may droop after it)
    std::array<double, kTable> tau{};  // non-decreasing torque at duty_min + k * step
  };
  [[nodiscard]] static Table build(const CompartmentCalibration& c, const char* what, int segment);
  [[nodiscard]] static double invert(const Table& t, double tau) noexcept;
  [[nodiscard]] static double forward(const Table& t, double duty) noexcept;

  std::vector<std::array<Table, 2>> tables_;
  double deadband_{0};
};

}  // namespace teleop::bridge
