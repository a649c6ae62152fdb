// Torque -> PWM (2.6.1.3): compartment selection, inversion, clamping, monotonicity, and
// the calibration file loader's error messages.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "teleop/bridge/torque_map.hpp"

namespace tb = teleop::bridge;

namespace {

tb::Calibration linear(double gain_a, double gain_b) {
  tb::Calibration c;
  tb::SegmentCalibration s;
  s.a.coefficients = {0, gain_a, 0, 0};
  s.b.coefficients = {0, gain_b, 0, 0};
  c.segments = {s, s};
  return c;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / (name + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}

std::string load_error(const std::string& path) {
  try {
    (void)tb::load_calibration(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TorqueToPwm, SignSelectsCompartmentAndLinearMapInverts) {
  const tb::TorqueToPwm map(linear(2.0, 1.0));
  EXPECT_NEAR(map.duty(0, 1.0), 0.5, 1e-9);    // A: tau = 2u
  EXPECT_NEAR(map.duty(0, -0.5), -0.5, 1e-9);  // B: |tau| = u
  EXPECT_EQ(map.duty(0, 0.0), 0.0);
}

TEST(TorqueToPwm, ClampsBeyondTheCompartmentsReach) {
  const tb::TorqueToPwm map(linear(2.0, 1.0));
  EXPECT_DOUBLE_EQ(map.duty(1, 100.0), 1.0);
  EXPECT_DOUBLE_EQ(map.duty(1, -100.0), -1.0);
  EXPECT_DOUBLE_EQ(map.max_torque(1, true), 2.0);
  EXPECT_EQ(map.duty(5, 1.0), 0.0) << "unknown segment must not drive anything";
  EXPECT_EQ(map.duty(0, std::nan("")), 0.0);
}

TEST(TorqueToPwm, InverseIsMonotonicEvenForADroopingFit) {
  tb::Calibration c = linear(1, 1);
  c.segments[0].a.coefficients = {0.0, 3.0, -4.0, 0.0};  // peaks at u = 0.375, then droops
  const tb::TorqueToPwm map(c);
  double last = -1;
  for (double tau = 0; tau < 1.0; tau += 0.005) {
    const double d = map.duty(0, tau);
    EXPECT_GE(d, last) << tau;
    last = d;
  }
  EXPECT_NEAR(map.duty(0, 10.0), 0.375, 0.005) << "saturate at the peak, not at duty_max";
  EXPECT_NEAR(map.torque(0, map.duty(0, 0.3)), 0.3, 1e-3);
}

TEST(TorqueToPwm, DeadBandAndDutyMinimum) {
  tb::Calibration c = linear(1, 1);
  c.torque_deadband = 0.01;
  c.segments[0].a.duty_min = 0.1;
  c.segments[0].a.coefficients = {-0.1, 1.0, 0, 0};  // moves from u = 0.1
  const tb::TorqueToPwm map(c);
  EXPECT_EQ(map.duty(0, 0.005), 0.0);
  EXPECT_NEAR(map.duty(0, 0.02), 0.12, 1e-6);
}

TEST(TorqueToPwm, CubicRoundTripsThroughForward) {
  tb::Calibration c = linear(1, 1);
  c.segments[1].b.coefficients = {0.0, 0.4, 0.9, -0.5};
  const tb::TorqueToPwm map(c);
  for (double tau = 0.05; tau < 0.75; tau += 0.05) EXPECT_NEAR(map.torque(1, map.duty(1, -tau)), -tau, 1e-4);
}

TEST(TorqueToPwm, RejectsPolynomialWithNoPositiveRange) {
  tb::Calibration c = linear(1, 1);
  c.segments[0].b.coefficients = {0, -1, 0, 0};
  EXPECT_THROW(tb::TorqueToPwm{c}, std::runtime_error);
}

TEST(CalibrationFile, SaveLoadRoundTrip) {
  tb::Calibration c = linear(1.5, 0.7);
  c.segments[1].a.coefficients = {0.01, 0.5, 0.3, -0.1};
  c.segments[1].a.duty_max = 0.9;
  const auto path =
      (std::filesystem::temp_directory_path() / ("calib_rt" + std::to_string(::getpid()) + ".yaml")).string();
  tb::save_calibration(path, c, "test");
  const tb::Calibration back = tb::load_calibration(path);
  ASSERT_EQ(back.segments.size(), 2u);
  EXPECT_DOUBLE_EQ(back.segments[1].a.coefficients[3], -0.1);
  EXPECT_DOUBLE_EQ(back.segments[1].a.duty_max, 0.9);
  EXPECT_DOUBLE_EQ(back.segments[0].b.coefficients[1], 0.7);
}

TEST(CalibrationFile, ErrorsNameFileAndField) {
  const auto p1 = write_temp(
      "c1", "stiffness: 1\nsegments:\n  - a: {coefficients: [0, 1, 0]}\n    b: {coefficients: [0, 1, 0, 0]}\n");
  const auto e1 = load_error(p1);
  EXPECT_NE(e1.find(p1), std::string::npos) << e1;
  EXPECT_NE(e1.find("segments[0].a.coefficients"), std::string::npos) << e1;

  const auto p2 = write_temp("c2", "segments: []\n");
  EXPECT_NE(load_error(p2).find("stiffness: missing"), std::string::npos) << load_error(p2);

  const auto p3 = write_temp("c3", "stiffness: soft\nsegments: []\n");
  EXPECT_NE(load_error(p3).find("stiffness: expected a number"), std::string::npos) << load_error(p3);

  const auto p4 = write_temp("c4",
                             "stiffness: 1\nsegments:\n  - a: {coefficients: [0, 1, 0, 0], duty_max: 1.5}\n    b: "
                             "{coefficients: [0, 1, 0, 0]}\n");
  EXPECT_NE(load_error(p4).find("segments[0].a: need 0 <= duty_min < duty_max <= 1"), std::string::npos)
      << load_error(p4);

  EXPECT_NE(load_error("/nonexistent/c.yaml").find("/nonexistent/c.yaml: cannot open file"), std::string::npos);
}

TEST(CalibrationFile, UnknownKeysAreRefusedAtEveryLevel) {
  const auto p1 = write_temp("c5", "stiffness: 1\ntorque_dead_band: 0.1\nsegments: []\n");
  EXPECT_NE(
      load_error(p1).find(p1 + ": torque_dead_band: unknown field (allowed: stiffness, torque_deadband, segments)"),
      std::string::npos)
      << load_error(p1);
  const auto p2 = write_temp(
      "c6", "stiffness: 1\nsegments:\n  - a: {coefficients: [0, 1, 0, 0]}\n    c: {coefficients: [0, 1, 0, 0]}\n");
  EXPECT_NE(load_error(p2).find("segments[0].c: unknown field (allowed: a, b)"), std::string::npos) << load_error(p2);
  const auto p3 = write_temp("c7",
                             "stiffness: 1\nsegments:\n  - a: {coefficients: [0, 1, 0, 0], dutymax: 1}\n    b: "
                             "{coefficients: [0, 1, 0, 0]}\n");
  EXPECT_NE(load_error(p3).find("segments[0].a.dutymax: unknown field"), std::string::npos) << load_error(p3);
}
