// The follower's hardware-plant config file: the shipped example loads, errors name the
// file and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "teleop/bridge/hardware_plant.hpp"

namespace tb = teleop::bridge;

namespace {

std::string config_with(const std::string& replace_from, const std::string& replace_to) {
  std::ifstream in(std::string(TELEOP_BRIDGE_CONFIG_DIR) + "/rig_emulated.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(replace_from);
  if (at != std::string::npos) text.replace(at, replace_from.size(), replace_to);
  const std::string cal = "calibration: calibration_emulated.yaml";
  const auto c = text.find(cal);
  if (c != std::string::npos)
    text.replace(c, cal.size(), "calibration: " + std::string(TELEOP_BRIDGE_CONFIG_DIR) + "/calibration_emulated.yaml");
  const auto p = (std::filesystem::temp_directory_path() / ("hw_cfg_" + std::to_string(::getpid()) + ".yaml")).string();
  std::ofstream(p) << text;
  return p;
}

std::string error_of(const std::string& path) {
  try {
    (void)tb::load_hardware_config(path);
  } catch (const std::exception& e) {
    std::filesystem::remove(path);
    return e.what();
  }
  std::filesystem::remove(path);
  return "";
}

}  // namespace

TEST(HardwareConfig, ShippedEmulatorConfigLoads) {
  const auto h = tb::load_hardware_config(std::string(TELEOP_BRIDGE_CONFIG_DIR) + "/rig_emulated.yaml");
  EXPECT_EQ(h.serial.device, "/tmp/teleop_pneumatic");
  EXPECT_EQ(h.serial.board.pwm_hz, 100);
  EXPECT_EQ(h.serial.board.pressure_limit, 1450);
  EXPECT_EQ(h.serial.board.segments, 3);
  EXPECT_EQ(h.calibration.segments.size(), 3u);
  ASSERT_TRUE(std::holds_alternative<tb::PlanarEstimatorConfig>(h.estimator));
  EXPECT_EQ(std::get<tb::PlanarEstimatorConfig>(h.estimator).clusters[3].lateral_marker, 65544);
  EXPECT_EQ(h.timing.max_jump_rad, 0.3);  // the rig's plausibility gate is on
}

namespace {

// One estimator field of the shipped rig config (`line` as it is written there): absent means
// `def`, each of `ok` loads as written, each of `bad` is refused with `why` naming the field.
void check_estimator_field(const std::string& line, double tb::EstimatorTiming::*field, double def,
                           std::initializer_list<std::pair<const char*, double>> ok,
                           std::initializer_list<const char*> bad, const std::string& why) {
  const std::string key = line.substr(0, line.find(':'));
  auto p = config_with("  " + line + "\n", "");
  {
    std::ifstream in(p);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_EQ(text.find(key + ":"), std::string::npos) << "the field was removed";
  }
  EXPECT_EQ(tb::load_hardware_config(p).timing.*field, def) << key << " absent";
  std::filesystem::remove(p);
  for (const auto& [text, want] : ok) {
    p = config_with(line, key + ": " + text);
    EXPECT_EQ(tb::load_hardware_config(p).timing.*field, want) << key << ": " << text;
    std::filesystem::remove(p);
  }
  for (const char* v : bad) {
    const std::string e = error_of(config_with(line, key + ": " + v));
    EXPECT_NE(e.find("estimator." + key + ": " + why), std::string::npos) << v << ": " << e;
  }
}

}  // namespace

// The velocity-noise window (the monitors' measurement allowance): 1 s, checked.
TEST(HardwareConfig, NoiseWindowComesFromTheConfigAndIsChecked) {
  check_estimator_field("noise_window_s: 1.0", &tb::EstimatorTiming::noise_window_s, 1.0, {{"2.5", 2.5}},
                        {"0", "-1", "61", ".nan"}, "must be in (0, 60] s");
}

// The extrapolation between frames (q_now): 0.025 s, 0 turns it off.
TEST(HardwareConfig, ExtrapolationComesFromTheConfigAndIsChecked) {
  check_estimator_field("extrapolate_s: 0.025", &tb::EstimatorTiming::extrapolate_s, 0.025, {{"0", 0.0}},
                        {"-0.01", "0.2", ".nan"}, "must be in [0, 0.1] s");
}

// The gate's threshold is the rig config's: absent means the default (on), 0 turns it off, and a
// negative or absurd one is refused naming the field.
TEST(HardwareConfig, PlausibilityGateComesFromTheConfigAndIsChecked) {
  check_estimator_field("max_jump_rad: 0.3", &tb::EstimatorTiming::max_jump_rad, 0.3, {{"0", 0.0}},
                        {"-0.1", "11", ".nan"}, "must be in [0, 10] rad");
}

TEST(HardwareConfig, ErrorsNameFileAndField) {
  auto p = config_with("pwm_hz: 100", "pwm_hz: 10");
  auto e = error_of(p);
  EXPECT_NE(e.find(p + ": serial.pwm_hz: must be 31..2000"), std::string::npos) << e;

  p = config_with("kind: planar", "kind: cubist");
  e = error_of(p);
  EXPECT_NE(e.find("estimator.kind: must be planar or spatial"), std::string::npos) << e;

  p = config_with("[65543, 65544]", "[65543]");
  e = error_of(p);
  EXPECT_NE(e.find("estimator.clusters[3]: expected [backbone_id, lateral_id]"), std::string::npos) << e;

  p = config_with("calibration: calibration_emulated.yaml", "calibration: missing_calibration.yaml");
  e = error_of(p);
  EXPECT_NE(e.find("missing_calibration.yaml: cannot open file"), std::string::npos) << e;

  // "" names the config's own folder: refused as a directory (yaml-cpp would leak reading it).
  p = config_with("calibration: calibration_emulated.yaml", "calibration: \"\"");
  e = error_of(p);
  EXPECT_NE(e.find(": is a directory, not a file"), std::string::npos) << e;

  p = config_with("  device: /tmp/teleop_pneumatic", "");
  e = error_of(p);
  EXPECT_NE(e.find("serial.device: missing"), std::string::npos) << e;

  // A heartbeat of 0 would flood the line; one beyond half the watchdog would let the board vent.
  for (const char* hb : {"0", "-5", "101"}) {
    p = config_with("watchdog_ms: 200", std::string("watchdog_ms: 200\n  heartbeat_ms: ") + hb);
    e = error_of(p);
    EXPECT_NE(e.find("serial.heartbeat_ms: must be 1 .. watchdog_ms / 2 (100)"), std::string::npos) << hb << ": " << e;
  }

  p = config_with("watchdog_ms: 200", "watchdog_ms: soon");
  e = error_of(p);
  EXPECT_NE(e.find("serial.watchdog_ms: wrong type ('soon')"), std::string::npos) << e;
}

// A misspelt key would leave its default in force without a word: every level refuses it.
TEST(HardwareConfig, UnknownKeysAreRefusedNamingTheAllowedOnes) {
  auto p = config_with("watchdog_ms: 200", "watchdog_msec: 200");
  auto e = error_of(p);
  EXPECT_NE(e.find(p + ": serial.watchdog_msec: unknown field (allowed: device, baud"), std::string::npos) << e;
  p = config_with("data_port: 1511", "data_prot: 1511");
  e = error_of(p);
  EXPECT_NE(e.find("natnet.data_prot: unknown field"), std::string::npos) << e;
  p = config_with("hold_s: 0.2", "hold: 0.2");
  e = error_of(p);
  EXPECT_NE(e.find("estimator.hold: unknown field"), std::string::npos) << e;
  p = config_with("command_rate_hz: 100", "command_rate: 100");
  e = error_of(p);
  EXPECT_NE(e.find(": command_rate: unknown field (allowed: serial, natnet, calibration, estimator, command_rate_hz)"),
            std::string::npos)
      << e;
}

TEST(HardwareConfig, SpatialEstimatorWithAlignment) {
  const auto p =
      (std::filesystem::temp_directory_path() / ("hw_spatial_" + std::to_string(::getpid()) + ".yaml")).string();
  std::ofstream(p) << "serial: {device: /dev/ttyACM0}\n"
                      "natnet: {server: 10.0.0.5, multicast: true}\n"
                      "calibration: " TELEOP_BRIDGE_CONFIG_DIR
                      "/calibration_emulated.yaml\n"
                      "estimator:\n  kind: spatial\n  rigid_bodies: [1, 2, 3, 4]\n"
                      "  alignment: [[0, 0, 0, 1], [0, 0, 0, 1], [1, 0, 0, 0], [0, 0, 0, 2]]\n";
  const auto h = tb::load_hardware_config(p);
  ASSERT_TRUE(std::holds_alternative<tb::SpatialEstimatorConfig>(h.estimator));
  const auto& s = std::get<tb::SpatialEstimatorConfig>(h.estimator);
  EXPECT_EQ(s.rigid_bodies.size(), 4u);
  ASSERT_EQ(s.body_to_backbone.size(), 4u);
  EXPECT_NEAR(s.body_to_backbone[3].w(), 1.0, 1e-12);  // normalised
  EXPECT_TRUE(h.natnet.multicast);
  std::ofstream(p) << "serial: {device: /dev/ttyACM0}\nnatnet: {}\n"
                      "calibration: " TELEOP_BRIDGE_CONFIG_DIR
                      "/calibration_emulated.yaml\n"
                      "estimator:\n  kind: spatial\n  rigid_bodies: [1, 2, 3, 4]\n  alignment: [[0, 0, 1]]\n";
  EXPECT_NE(error_of(p).find("estimator.alignment: expected one [qx, qy, qz, qw] per rigid body"), std::string::npos);
}

TEST(HardwareConfig, SpatialEstimatorChartIsReadAndChecked) {
  const auto p =
      (std::filesystem::temp_directory_path() / ("hw_chart_" + std::to_string(::getpid()) + ".yaml")).string();
  auto write = [&](const std::string& chart_line) {
    std::ofstream(p) << "serial: {device: /dev/ttyACM0}\nnatnet: {}\n"
                        "calibration: " TELEOP_BRIDGE_CONFIG_DIR
                        "/calibration_emulated.yaml\n"
                        "estimator:\n  kind: spatial\n  rigid_bodies: [1, 2, 3, 4]\n" +
                            chart_line;
  };
  write("  chart: bend_vector\n");
  EXPECT_EQ(std::get<tb::SpatialEstimatorConfig>(tb::load_hardware_config(p).estimator).chart,
            teleop::model::PccChart::kBendVector);
  write("  chart: bend_angle\n");
  EXPECT_EQ(std::get<tb::SpatialEstimatorConfig>(tb::load_hardware_config(p).estimator).chart,
            teleop::model::PccChart::kBendAngle);
  write("");  // the default is the dissertation's (theta, phi)
  EXPECT_EQ(std::get<tb::SpatialEstimatorConfig>(tb::load_hardware_config(p).estimator).chart,
            teleop::model::PccChart::kBendAngle);
  write("  chart: sideways\n");
  EXPECT_NE(error_of(p).find(p + ": estimator.chart: must be bend_angle or bend_vector, got 'sideways'"),
            std::string::npos);
  const auto planar = config_with("lateral_side: 1", "lateral_side: 1\n  chart: bend_vector");
  const std::string e = error_of(planar);
  EXPECT_NE(e.find("estimator.chart: only for kind spatial"), std::string::npos) << e;
}

TEST(HardwareConfig, RigidBodiesByNameAndBitstreamAreReadAndChecked) {
  const auto p =
      (std::filesystem::temp_directory_path() / ("hw_names_" + std::to_string(::getpid()) + ".yaml")).string();
  auto write = [&](const std::string& natnet, const std::string& bodies) {
    std::ofstream(p) << "serial: {device: /dev/ttyACM0}\nnatnet: " << natnet << "\n"
                     << "calibration: " TELEOP_BRIDGE_CONFIG_DIR "/calibration_emulated.yaml\n"
                     << "estimator:\n  kind: spatial\n"
                     << bodies;
  };
  write("{bitstream: '3.1'}", "  rigid_body_names: [base, segment_1, segment_2, segment_3]\n");
  const auto h = tb::load_hardware_config(p);
  ASSERT_EQ(h.rigid_body_names.size(), 4u);
  EXPECT_EQ(h.rigid_body_names[3], "segment_3");
  EXPECT_EQ(std::get<tb::SpatialEstimatorConfig>(h.estimator).rigid_bodies.size(), 4u);
  EXPECT_EQ(h.natnet.requested_version, (tb::natnet::Version{3, 1, 0, 0}));
  EXPECT_TRUE(tb::load_hardware_config(config_with("data_port: 1511", "data_port: 1511")).rigid_body_names.empty());

  write("{}", "  rigid_bodies: [1, 2, 3, 4]\n  rigid_body_names: [a, b, c, d]\n");
  EXPECT_NE(error_of(p).find(p + ": estimator.rigid_body_names: give rigid_bodies (ids) or rigid_body_names, not both"),
            std::string::npos);
  write("{}", "  rigid_body_names: [base, segment_1]\n");
  EXPECT_NE(error_of(p).find("estimator.rigid_body_names: need segments + 1 rigid bodies"), std::string::npos);
  write("{}", "  rigid_body_names: [base, '', c, d]\n");
  EXPECT_NE(error_of(p).find("estimator.rigid_body_names[1]: must be a non-empty name"), std::string::npos);
  write("{bitstream: '4.2'}", "  rigid_bodies: [1, 2, 3, 4]\n");
  auto e = error_of(p);
  EXPECT_NE(e.find(p + ": natnet.bitstream: NatNet 4.2 is not supported (supported: 3.0, 3.1, 4.0, 4.1"),
            std::string::npos)
      << e;
  write("{multicast: true, bitstream: '4.1'}", "  rigid_bodies: [1, 2, 3, 4]\n");
  e = error_of(p);
  EXPECT_NE(e.find("natnet.bitstream: Motive switches the stream version for unicast clients only"), std::string::npos)
      << e;
}
