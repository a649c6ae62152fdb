#include "teleop/bridge/hardware_plant.hpp"

#include <yaml-cpp/yaml.h>

#include "teleop/delay/yaml_fields.hpp"

#include <cmath>
#include <filesystem>
#include <ios>
#include <stdexcept>
#include <type_traits>

namespace teleop::bridge {

namespace {

struct Ctx {
  std::string file;
  [[noreturn]] void fail(const std::string& field, const std::string& why) const {
    throw std::runtime_error(file + ": " + field + ": " + why);
  }
  template <class T>
  T get(const YAML::Node& parent, const std::string& key, const std::string& field, T fallback) const {
    const YAML::Node n = parent[key];
    if (!n) return fallback;
    // yaml-cpp reads a null (~) as the string "null": a path or name must be written out.
    if constexpr (std::is_same_v<T, std::string>)
      if (!n.IsScalar()) fail(field, "expected a string");
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(field, "wrong type ('" + (n.IsScalar() ? n.Scalar() : std::string("non-scalar")) + "')");
    }
  }
  template <class T>
  T need(const YAML::Node& parent, const std::string& key, const std::string& field) const {
    if (!parent[key]) fail(field, "missing");
    return get<T>(parent, key, field, T{});
  }
  // A misspelt key would silently leave its default in force: refuse it, naming what is allowed.
  void keys(const YAML::Node& n, const std::string& field, std::initializer_list<const char*> allowed) const {
    delay::yaml::check_keys(n, delay::yaml::Ctx{file, field}, allowed);
  }
};

}  // namespace

namespace {

// serial: the board's link and the limits it is told at HELLO.
void read_serial(const Ctx& c, const YAML::Node& root, HardwarePlantConfig& h) {
  const YAML::Node s = root["serial"];
  if (!s || !s.IsMap()) c.fail("serial", "missing or not a map");
  c.keys(s, "serial",
         {"device", "baud", "pressure_limit_kpa", "duty_limit", "duty_slew_per_10ms", "pwm_hz", "watchdog_ms",
          "heartbeat_ms"});
  h.serial.device = c.need<std::string>(s, "device", "serial.device");
  h.serial.baud = c.get<int>(s, "baud", "serial.baud", 115200);
  const double pressure_kpa = c.get<double>(s, "pressure_limit_kpa", "serial.pressure_limit_kpa", 145.0);
  const double duty_limit = c.get<double>(s, "duty_limit", "serial.duty_limit", 1.0);
  const double slew = c.get<double>(s, "duty_slew_per_10ms", "serial.duty_slew_per_10ms", 0.1);
  const int pwm = c.get<int>(s, "pwm_hz", "serial.pwm_hz", 100);
  const int wd = c.get<int>(s, "watchdog_ms", "serial.watchdog_ms", 200);
  if (pwm < 31 || pwm > 2000) c.fail("serial.pwm_hz", "must be 31..2000 (16-bit timer, prescaler 8)");
  if (wd < 20 || wd > 2000) c.fail("serial.watchdog_ms", "must be 20..2000");
  if (!(pressure_kpa > 0 && pressure_kpa < 6553)) c.fail("serial.pressure_limit_kpa", "must be in (0, 6553)");
  if (!(duty_limit >= 0 && duty_limit <= 1)) c.fail("serial.duty_limit", "must be in [0, 1]");
  if (!(slew > 0 && slew <= 1)) c.fail("serial.duty_slew_per_10ms", "must be in (0, 1]");
  h.serial.board.pwm_hz = static_cast<std::uint16_t>(pwm);
  h.serial.board.watchdog_ms = static_cast<std::uint16_t>(wd);
  h.serial.board.pressure_limit = static_cast<std::uint16_t>(std::lround(pressure_kpa * 10));
  h.serial.board.duty_limit = static_cast<std::uint16_t>(std::lround(duty_limit * TPU_DUTY_FULL));
  h.serial.board.duty_slew = static_cast<std::uint16_t>(std::max(1L, std::lround(slew * TPU_DUTY_FULL)));
  // At least two heartbeats inside the board's watchdog; 0 or less would send one every loop pass.
  const int hb = c.get<int>(s, "heartbeat_ms", "serial.heartbeat_ms", wd / 4);
  if (hb < 1 || hb > wd / 2)
    c.fail("serial.heartbeat_ms", "must be 1 .. watchdog_ms / 2 (" + std::to_string(wd / 2) + ")");
  h.serial.heartbeat_interval = std::chrono::milliseconds(hb);
}

// natnet: Motive's addresses and ports, and the stream version to ask for.
void read_natnet(const Ctx& c, const YAML::Node& root, HardwarePlantConfig& h) {
  const YAML::Node n = root["natnet"];
  if (!n || !n.IsMap()) c.fail("natnet", "missing or not a map");
  c.keys(n, "natnet", {"server", "local", "multicast", "group", "command_port", "data_port", "bitstream"});
  h.natnet.server_address = c.get<std::string>(n, "server", "natnet.server", "127.0.0.1");
  h.natnet.local_address = c.get<std::string>(n, "local", "natnet.local", "0.0.0.0");
  h.natnet.multicast = c.get<bool>(n, "multicast", "natnet.multicast", false);
  h.natnet.multicast_group = c.get<std::string>(n, "group", "natnet.group", natnet::kDefaultMulticastGroup);
  h.natnet.command_port = c.get<std::uint16_t>(n, "command_port", "natnet.command_port", natnet::kCommandPort);
  h.natnet.data_port = c.get<std::uint16_t>(n, "data_port", "natnet.data_port", natnet::kDataPort);
  // Optional: the stream version to switch Motive to ("Bitstream,M.m"; unicast, 4.x servers).
  if (n["bitstream"]) {
    const auto text = c.get<std::string>(n, "bitstream", "natnet.bitstream", "");
    try {
      h.natnet.requested_version = natnet::parse_supported_version(text, "natnet.bitstream");
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(c.file + ": " + e.what());
    }
    if (h.natnet.multicast) c.fail("natnet.bitstream", "Motive switches the stream version for unicast clients only");
  }
}

// estimator kind planar: marker clusters, one per segment end.
void read_planar_estimator(const Ctx& c, const YAML::Node& e, HardwarePlantConfig& h) {
  PlanarEstimatorConfig p;
  const YAML::Node cl = e["clusters"];
  if (!cl || !cl.IsSequence()) c.fail("estimator.clusters", "expected a list of [backbone_id, lateral_id]");
  for (std::size_t i = 0; i < cl.size(); ++i) {
    const std::string f = "estimator.clusters[" + std::to_string(i) + "]";
    if (!cl[i].IsSequence() || cl[i].size() != 2) c.fail(f, "expected [backbone_id, lateral_id]");
    try {
      p.clusters.push_back({cl[i][0].as<std::int32_t>(), cl[i][1].as<std::int32_t>()});
    } catch (const YAML::Exception&) {
      c.fail(f, "marker ids must be integers");
    }
  }
  p.lateral_side = c.get<int>(e, "lateral_side", "estimator.lateral_side", 1);
  if (p.lateral_side != 1 && p.lateral_side != -1) c.fail("estimator.lateral_side", "must be 1 or -1");
  if (p.clusters.size() != h.calibration.segments.size() + 1)
    c.fail("estimator.clusters", "need segments + 1 = " + std::to_string(h.calibration.segments.size() + 1) +
                                     " clusters (the calibration has " + std::to_string(h.calibration.segments.size()) +
                                     " segments)");
  if (e["chart"]) c.fail("estimator.chart", "only for kind spatial (planar q is one curvature per segment)");
  h.estimator = p;
}

// estimator kind spatial: rigid bodies by id or Motive name, their alignment, the model's chart.
void read_spatial_estimator(const Ctx& c, const YAML::Node& e, HardwarePlantConfig& h) {
  SpatialEstimatorConfig p;
  const YAML::Node rb = e["rigid_bodies"];
  const YAML::Node names = e["rigid_body_names"];
  if (rb && names) c.fail("estimator.rigid_body_names", "give rigid_bodies (ids) or rigid_body_names, not both");
  if (names) {
    // Names as Motive lists them; resolved to ids from its model definitions at start-up.
    if (!names.IsSequence()) c.fail("estimator.rigid_body_names", "expected a list of Motive rigid-body names");
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string f = "estimator.rigid_body_names[" + std::to_string(i) + "]";
      if (!names[i].IsScalar() || names[i].Scalar().empty()) c.fail(f, "must be a non-empty name");
      h.rigid_body_names.push_back(names[i].Scalar());
      p.rigid_bodies.push_back(0);  // placeholder until start() resolves the name
    }
  } else {
    if (!rb || !rb.IsSequence())
      c.fail("estimator.rigid_bodies", "expected a list of rigid-body ids (or rigid_body_names: a list of names)");
    for (std::size_t i = 0; i < rb.size(); ++i) {
      try {
        p.rigid_bodies.push_back(rb[i].as<std::int32_t>());
      } catch (const YAML::Exception&) {
        c.fail("estimator.rigid_bodies[" + std::to_string(i) + "]", "must be an integer");
      }
    }
  }
  const char* list = names ? "estimator.rigid_body_names" : "estimator.rigid_bodies";
  if (p.rigid_bodies.size() != h.calibration.segments.size() + 1) c.fail(list, "need segments + 1 rigid bodies");
  // Optional: per body, the rotation [qx, qy, qz, qw] from its frame to the backbone frame.
  if (const YAML::Node al = e["alignment"]) {
    if (!al.IsSequence() || al.size() != p.rigid_bodies.size())
      c.fail("estimator.alignment", "expected one [qx, qy, qz, qw] per rigid body");
    for (std::size_t i = 0; i < al.size(); ++i) {
      const std::string f = "estimator.alignment[" + std::to_string(i) + "]";
      if (!al[i].IsSequence() || al[i].size() != 4) c.fail(f, "expected [qx, qy, qz, qw]");
      try {
        Eigen::Quaterniond q(al[i][3].as<double>(), al[i][0].as<double>(), al[i][1].as<double>(),
                             al[i][2].as<double>());
        // squaredNorm, not norm: a huge component overflows it to inf and normalized() to zeros.
        if (!(std::isfinite(q.squaredNorm()) && q.squaredNorm() > 0.25)) c.fail(f, "not a rotation (norm ~0 or huge)");
        p.body_to_backbone.push_back(q.normalized());
      } catch (const YAML::Exception&) {
        c.fail(f, "components must be numbers");
      }
    }
  }
  // The follower model's chart: bend_angle = (theta, phi) (spatial2_sim), bend_vector =
  // theta (cos phi, sin phi) (spatial2_sim_cv).
  const std::string chart = c.get<std::string>(e, "chart", "estimator.chart", "bend_angle");
  if (chart == "bend_vector")
    p.chart = model::PccChart::kBendVector;
  else if (chart != "bend_angle")
    c.fail("estimator.chart", "must be bend_angle or bend_vector, got '" + chart + "'");
  h.estimator = p;
}

// estimator timing: hold, the alpha-beta filter, the plausibility gate and the velocity-noise window.
void read_estimator_timing(const Ctx& c, const YAML::Node& e, HardwarePlantConfig& h) {
  h.timing.hold_s = c.get<double>(e, "hold_s", "estimator.hold_s", 0.1);
  h.timing.alpha = c.get<double>(e, "alpha", "estimator.alpha", 0.5);
  h.timing.beta = c.get<double>(e, "beta", "estimator.beta", 0.1);
  if (!(h.timing.hold_s >= 0)) c.fail("estimator.hold_s", "must be >= 0");
  if (!(h.timing.alpha > 0 && h.timing.alpha <= 1)) c.fail("estimator.alpha", "must be in (0, 1]");
  if (!(h.timing.beta > 0 && h.timing.beta < 2)) c.fail("estimator.beta", "must be in (0, 2)");
  // The plausibility gate (EstimatorTiming::max_jump_rad): on by default for a rig. A frame of the
  // rig's fastest motion at 120 Hz moves < 0.1 rad; a swapped marker pair moves a segment ~0.47 rad.
  h.timing.max_jump_rad = c.get<double>(e, "max_jump_rad", "estimator.max_jump_rad", 0.3);
  if (!(h.timing.max_jump_rad >= 0 && h.timing.max_jump_rad <= 10))
    c.fail("estimator.max_jump_rad", "must be in [0, 10] rad (0 turns the gate off)");
  h.timing.noise_window_s = c.get<double>(e, "noise_window_s", "estimator.noise_window_s", 1.0);
  if (!(h.timing.noise_window_s > 0 && h.timing.noise_window_s <= 60))
    c.fail("estimator.noise_window_s", "must be in (0, 60] s");
  h.timing.extrapolate_s = c.get<double>(e, "extrapolate_s", "estimator.extrapolate_s", 0.025);
  if (!(h.timing.extrapolate_s >= 0 && h.timing.extrapolate_s <= 0.1))
    c.fail("estimator.extrapolate_s", "must be in [0, 0.1] s (0: no extrapolation)");
}

}  // namespace

HardwarePlantConfig load_hardware_config(const std::string& path) {
  Ctx c{path};
  const YAML::Node root = delay::yaml::load_file(path);  // also refuses a directory (calibration: "")
  HardwarePlantConfig h;
  if (!root.IsMap()) c.fail("(top level)", "expected a map");
  c.keys(root, "", {"serial", "natnet", "calibration", "estimator", "command_rate_hz"});
  read_serial(c, root, h);
  read_natnet(c, root, h);
  const std::string cal = c.need<std::string>(root, "calibration", "calibration");
  std::filesystem::path cal_path(cal);
  if (cal_path.is_relative()) cal_path = std::filesystem::path(path).parent_path() / cal_path;
  h.calibration = load_calibration(cal_path.string());  // names its own file and field

  const YAML::Node e = root["estimator"];
  if (!e || !e.IsMap()) c.fail("estimator", "missing or not a map");
  c.keys(e, "estimator",
         {"kind", "clusters", "lateral_side", "rigid_bodies", "rigid_body_names", "alignment", "chart", "hold_s",
          "alpha", "beta", "max_jump_rad", "noise_window_s", "extrapolate_s"});
  const std::string kind = c.need<std::string>(e, "kind", "estimator.kind");
  if (kind == "planar") {
    read_planar_estimator(c, e, h);
  } else if (kind == "spatial") {
    read_spatial_estimator(c, e, h);
  } else {
    c.fail("estimator.kind", "must be planar or spatial, got '" + kind + "'");
  }
  read_estimator_timing(c, e, h);
  h.command_rate_hz = c.get<double>(root, "command_rate_hz", "command_rate_hz", 100.0);
  if (!(h.command_rate_hz > 0 && h.command_rate_hz <= 1000)) c.fail("command_rate_hz", "must be in (0, 1000]");
  h.serial.board.segments = static_cast<std::uint8_t>(h.calibration.segments.size());
  if (h.calibration.segments.size() > TPU_MAX_SEGMENTS)
    c.fail("calibration", "more than " + std::to_string(TPU_MAX_SEGMENTS) + " segments");
  return h;
}

namespace {
ConfigurationEstimator make_estimator(const HardwarePlantConfig& c) {
  return std::visit([&](const auto& e) { return ConfigurationEstimator(e, c.timing); }, c.estimator);
}
}  // namespace

HardwarePlant::HardwarePlant(HardwarePlantConfig cfg)
    : cfg_(std::move(cfg)),
      map_(cfg_.calibration),
      link_(cfg_.serial),
      mocap_(std::make_unique<NatNetClient>(cfg_.natnet)),
      estimator_(make_estimator(cfg_)),
      frame_(std::make_unique<StampedFrame>()) {
  estimate_ = estimator_.estimate(0.0);
}

bool HardwarePlant::start(Clock::time_point deadline) {
  mocap_->open();
  const bool by_name = !cfg_.rigid_body_names.empty();
  if (by_name || cfg_.natnet.requested_version.major != 0) mocap_->connect(deadline, by_name);
  if (by_name) {
    auto& spatial = std::get<SpatialEstimatorConfig>(cfg_.estimator);
    const auto& defs = mocap_->model_definitions();
    for (std::size_t i = 0; i < cfg_.rigid_body_names.size(); ++i) {
      const auto* rb = defs.find_rigid_body(cfg_.rigid_body_names[i]);
      if (!rb) {
        std::string known;
        for (const auto& d : defs.rigid_bodies) known += (known.empty() ? "" : ", ") + d.name;
        throw std::runtime_error(
            "estimator.rigid_body_names[" + std::to_string(i) + "]: '" + cfg_.rigid_body_names[i] +
            "' is not a rigid body in Motive's model definitions (it has: " + (known.empty() ? "none" : known) + ")");
      }
      spatial.rigid_bodies[i] = rb->id;
    }
    estimator_ = make_estimator(cfg_);
    estimate_ = estimator_.estimate(0.0);
  }
  return link_.connect(deadline);
}

void HardwarePlant::step(Clock::time_point now, std::span<const double> tau) noexcept {
  link_.service(now);
  if (mocap_->poll(*frame_)) {
    const double t = frame_->exposure_valid ? frame_->exposure_host_s : to_seconds(frame_->received);
    estimator_.update(frame_->frame, t);
    status_.mocap_latency_s = frame_->exposure_valid ? frame_->latency_s : 0.0;
  }
  estimate_ = estimator_.estimate(to_seconds(now));
  status_.link = link_.state();
  status_.fault_bits = link_.telemetry().fault_bits;
  status_.telemetry_age_s =
      link_.telemetry().valid ? std::chrono::duration<double>(now - link_.telemetry().received).count() : -1.0;
  status_.mocap = estimate_.status;
  status_.mocap_age_s = estimate_.age_s;
  if (now < next_command_) return;
  next_command_ =
      now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / cfg_.command_rate_hz));
  const int n = map_.segments();
  for (int i = 0; i < n; ++i)
    duty_[static_cast<std::size_t>(i)] =
        i < static_cast<int>(tau.size()) ? map_.duty(i, tau[static_cast<std::size_t>(i)]) : 0.0;
  if (link_.send_duties({duty_.data(), static_cast<std::size_t>(n)}, now) == LinkError::kOk) ++status_.duty_frames_sent;
}

}  // namespace teleop::bridge
