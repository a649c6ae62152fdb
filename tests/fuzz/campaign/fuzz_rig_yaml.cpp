// libFuzzer target: a hardware rig config (bridge/config/rig_*.yaml) through
// load_hardware_config, the loader behind teleop_follower --plant hardware. The calibration
// it names is resolved next to it: the scratch directory holds a valid one under the name the
// shipped config uses (calibration_emulated.yaml), so the fuzzer gets past it. Contract: a
// config, or std::runtime_error naming the rig file or the calibration file; a config that
// loads has unit rotations, finite timing and a board setup within the protocol's ranges.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fuzz_support.hpp"
#include "teleop/bridge/hardware_plant.hpp"

#ifndef TELEOP_FUZZ_SOURCE_DIR
#error "TELEOP_FUZZ_SOURCE_DIR (the source tree) is set by tests/fuzz/campaign/CMakeLists.txt"
#endif

namespace br = teleop::bridge;
using teleop::fuzz::finding;

TELEOP_FUZZ_YAML_MUTATOR()

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool calibration_written = [] {
    std::ifstream in(TELEOP_FUZZ_SOURCE_DIR "/bridge/config/calibration_emulated.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    if (ss.str().empty()) finding("cannot read bridge/config/calibration_emulated.yaml");
    (void)teleop::fuzz::write_file("calibration_emulated.yaml", ss.str());
    return true;
  }();
  (void)calibration_written;
  const std::string path = teleop::fuzz::write_file("rig.yaml", data, size);
  // An error names the rig file, or the calibration file it names (load_calibration's errors):
  // the expected prefix is the latter when the input names one, else the rig file.
  std::string prefix = path;
  try {
    const YAML::Node root = YAML::Load(std::string(reinterpret_cast<const char*>(data), size));
    if (root.IsMap() && root["calibration"] && root["calibration"].IsScalar()) {
      std::filesystem::path cal(root["calibration"].Scalar());
      if (cal.is_relative()) cal = std::filesystem::path(path).parent_path() / cal;
      prefix = cal.string();
      prefix = prefix.substr(0, prefix.find('\0'));  // the file opened is the name up to a NUL
    }
  } catch (const YAML::Exception&) {
  }
  br::HardwarePlantConfig h;
  bool loaded = false;
  try {
    h = br::load_hardware_config(path);
    loaded = true;
  } catch (const YAML::Exception& e) {
    finding(std::string("yaml-cpp exception escaped the loader: ") + e.what());
  } catch (const std::runtime_error& e) {
    const std::string_view what = e.what();
    if (what.substr(0, path.size()) != path && what.substr(0, prefix.size()) != prefix)
      finding("error names neither the rig file nor its calibration: " + std::string(what));
  } catch (const std::exception& e) {
    finding(std::string("unexpected exception type: ") + e.what());
  }
  if (!loaded) return 0;
  if (!(h.command_rate_hz > 0 && h.command_rate_hz <= 1000)) finding("command_rate_hz out of range accepted");
  if (!std::isfinite(h.timing.hold_s) || !std::isfinite(h.timing.alpha) || !std::isfinite(h.timing.beta))
    finding("estimator timing: non-finite value accepted");
  if (h.serial.heartbeat_interval.count() <= 0) finding("serial.heartbeat_ms <= 0 accepted");
  if (h.serial.board.duty_slew == 0) finding("serial.duty_slew_per_10ms rounds to 0");
  if (const auto* sp = std::get_if<br::SpatialEstimatorConfig>(&h.estimator)) {
    for (const auto& q : sp->body_to_backbone)
      if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-9)
        finding("estimator.alignment: not a unit rotation accepted");
  }
  return 0;
}
