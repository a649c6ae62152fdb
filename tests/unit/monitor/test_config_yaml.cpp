#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "teleop/monitor/config_yaml.hpp"

using namespace teleop::monitor;

namespace {
std::string error_of(const std::string& yaml) {
  try {
    (void)parse_monitor_settings(YAML::Load(yaml), "scenario.yaml", "monitor");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(MonitorSettings, ParsesEverySectionWithUnits) {
  const auto m = parse_monitor_settings(YAML::Load(R"(
model: nominal
dissipation: {window_ms: 80, abs_tol: 1e-5}
bound: {transient_s: 3, dwell_ms: 200, with_forces: true}
late_window: 500
lambda_scheduler: {enabled: false, margin: 0.1, accel: 5}
passivity: {enabled: true, alpha_max: 50, observer_only: true}
supervisor: {ramp_up_ms: 1500, late_degrade: 0.1, late_recover: 0.02, leader_damping: 30, couple_gap_m: 0.4}
)"),
                                        "s.yaml", "monitor");
  EXPECT_FALSE(m.model_is_truth);
  EXPECT_DOUBLE_EQ(m.dissipation.window_s, 0.08);
  EXPECT_DOUBLE_EQ(m.dissipation.abs_tol, 1e-5);
  EXPECT_DOUBLE_EQ(m.bound.dwell_s, 0.2);
  EXPECT_TRUE(m.bound.with_forces);
  EXPECT_EQ(m.late_window, 500u);
  EXPECT_FALSE(m.lambda_scheduler_enabled);
  EXPECT_DOUBLE_EQ(m.lambda_scheduler.margin, 0.1);
  EXPECT_TRUE(m.passivity_enabled);
  EXPECT_FALSE(m.passivity.control);
  EXPECT_DOUBLE_EQ(m.supervisor.ramp_up_s, 1.5);
  EXPECT_DOUBLE_EQ(m.supervisor.leader_damping, 30.0);
  EXPECT_DOUBLE_EQ(m.supervisor.couple_gap_m, 0.4);
}

TEST(MonitorSettings, AbsentSectionGivesDefaults) {
  const auto m = parse_monitor_settings(YAML::Node(), "s.yaml", "monitor");
  EXPECT_TRUE(m.model_is_truth);
  EXPECT_DOUBLE_EQ(m.dissipation.window_s, DissipationConfig{}.window_s);
}

TEST(MonitorSettings, ErrorsNameFileFieldAndReason) {
  EXPECT_NE(error_of("model: guess").find("scenario.yaml: monitor.model: unknown model 'guess'"), std::string::npos);
  EXPECT_NE(error_of("dissipation: {window_ms: 0}").find("monitor.dissipation.window_s: must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of("bound: {dwel_s: 1}").find("monitor.bound.dwel_s: unknown field"), std::string::npos);
  EXPECT_NE(
      error_of("supervisor: {late_degrade: 0.01, late_recover: 0.05}").find("must be < late_degrade (hysteresis)"),
      std::string::npos);
  EXPECT_NE(error_of("supervisor: {couple_gap_m: 0}").find("monitor.supervisor.couple_gap_m: must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of("lambda_scheduler: {margin: 1.5}").find("monitor.lambda_scheduler.margin: must be < 1"),
            std::string::npos);
  EXPECT_NE(error_of("late_window: -3").find("monitor.late_window: expected a non-negative integer"),
            std::string::npos);
  EXPECT_NE(error_of("passivity: {enabled: maybe}").find("monitor.passivity.enabled: expected true or false"),
            std::string::npos);
}
