#include "teleop/bridge/torque_map.hpp"

#include <yaml-cpp/yaml.h>

#include "teleop/delay/yaml_fields.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <ios>
#include <stdexcept>

namespace teleop::bridge {

namespace {

[[noreturn]] void field_error(const std::string& file, const std::string& field, const std::string& why) {
  throw std::runtime_error(file + ": " + field + ": " + why);
}

double number(const YAML::Node& n, const std::string& file, const std::string& field) {
  if (!n) field_error(file, field, "missing");
  if (!n.IsScalar()) field_error(file, field, "expected a number");
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) field_error(file, field, "not finite");
    return v;
  } catch (const YAML::Exception&) {
    field_error(file, field, "expected a number, got '" + n.Scalar() + "'");
  }
}

CompartmentCalibration compartment(const YAML::Node& n, const std::string& file, const std::string& field) {
  if (!n || !n.IsMap()) field_error(file, field, "missing or not a map");
  delay::yaml::check_keys(n, delay::yaml::Ctx{file, field}, {"coefficients", "duty_min", "duty_max"});
  CompartmentCalibration c;
  const YAML::Node co = n["coefficients"];
  if (!co || !co.IsSequence() || co.size() != 4)
    field_error(file, field + ".coefficients", "expected a list of 4 numbers [c0, c1, c2, c3]");
  for (std::size_t i = 0; i < 4; ++i)
    c.coefficients[i] = number(co[i], file, field + ".coefficients[" + std::to_string(i) + "]");
  c.duty_min = n["duty_min"] ? number(n["duty_min"], file, field + ".duty_min") : 0.0;
  c.duty_max = n["duty_max"] ? number(n["duty_max"], file, field + ".duty_max") : 1.0;
  if (c.duty_min < 0 || c.duty_max > 1 || !(c.duty_min < c.duty_max))
    field_error(file, field, "need 0 <= duty_min < duty_max <= 1");
  return c;
}

}  // namespace

double evaluate_polynomial(const std::array<double, 4>& c, double u) noexcept {
  return c[0] + u * (c[1] + u * (c[2] + u * c[3]));
}

Calibration load_calibration(const std::string& path) {
  const YAML::Node root = delay::yaml::load_file(path);  // also refuses a directory (calibration: "")
  if (!root.IsMap()) field_error(path, "(root)", "expected a map");
  // A misspelt key would silently leave its default in force: refuse it, naming what is allowed.
  delay::yaml::check_keys(root, delay::yaml::Ctx{path, ""}, {"stiffness", "torque_deadband", "segments"});
  Calibration c;
  c.stiffness = number(root["stiffness"], path, "stiffness");
  if (!(c.stiffness > 0)) field_error(path, "stiffness", "must be > 0");
  if (root["torque_deadband"]) {
    c.torque_deadband = number(root["torque_deadband"], path, "torque_deadband");
    if (c.torque_deadband < 0) field_error(path, "torque_deadband", "must be >= 0");
  }
  const YAML::Node segs = root["segments"];
  if (!segs || !segs.IsSequence() || segs.size() == 0) field_error(path, "segments", "expected a non-empty list");
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const std::string f = "segments[" + std::to_string(i) + "]";
    if (!segs[i].IsMap()) field_error(path, f, "expected a map with a and b");
    delay::yaml::check_keys(segs[i], delay::yaml::Ctx{path, f}, {"a", "b"});
    SegmentCalibration s;
    s.a = compartment(segs[i]["a"], path, f + ".a");
    s.b = compartment(segs[i]["b"], path, f + ".b");
    c.segments.push_back(s);
  }
  try {
    (void)TorqueToPwm(c);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return c;
}

void save_calibration(const std::string& path, const Calibration& c, const std::string& comment) {
  YAML::Emitter y;
  y.SetDoublePrecision(10);
  y << YAML::BeginMap;
  y << YAML::Key << "stiffness" << YAML::Value << c.stiffness;
  y << YAML::Key << "torque_deadband" << YAML::Value << c.torque_deadband;
  y << YAML::Key << "segments" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : c.segments) {
    y << YAML::BeginMap;
    for (const auto* which : {"a", "b"}) {
      const CompartmentCalibration& cc = which[0] == 'a' ? s.a : s.b;
      y << YAML::Key << which << YAML::Value << YAML::BeginMap;
      y << YAML::Key << "coefficients" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (double v : cc.coefficients) y << v;
      y << YAML::EndSeq;
      y << YAML::Key << "duty_min" << YAML::Value << cc.duty_min;
      y << YAML::Key << "duty_max" << YAML::Value << cc.duty_max;
      y << YAML::EndMap;
    }
    y << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "# Torque -> PWM calibration (2.6.1.3): per compartment tau = c0 + c1 u + c2 u^2 + c3 u^3,\n"
         "# u = duty in [0, 1], tau [Nm] = stiffness * steady curvature. a: tau > 0, b: tau < 0.\n";
  if (!comment.empty()) out << "# " << comment << "\n";
  out << y.c_str() << "\n";
}

TorqueToPwm::Table TorqueToPwm::build(const CompartmentCalibration& c, const char* what, int segment) {
  Table t;
  t.duty_min = c.duty_min;
  t.duty_max = c.duty_max;
  const double step = (c.duty_max - c.duty_min) / (kTable - 1);
  double envelope = -INFINITY;
  for (int k = 0; k < kTable; ++k) {
    const double tau = evaluate_polynomial(c.coefficients, c.duty_min + k * step);
    if (!std::isfinite(tau))  // coefficients near 1e308: an infinite torque would make every duty NaN or 1
      throw std::runtime_error("segments[" + std::to_string(segment) + "]." + what +
                               ": polynomial is not finite on [duty_min, duty_max]");
    envelope = std::max(envelope, tau);
    t.tau[k] = envelope;  // monotone envelope: the inverse never runs backwards
  }
  const auto first_max = std::lower_bound(t.tau.begin(), t.tau.end(), t.tau.back());
  t.duty_at_max = c.duty_min + static_cast<double>(first_max - t.tau.begin()) * step;
  if (!(t.tau.back() > std::max(t.tau.front(), 0.0))) {
    throw std::runtime_error("segments[" + std::to_string(segment) + "]." + what +
                             ": polynomial produces no positive torque range on [duty_min, duty_max]");
  }
  return t;
}

TorqueToPwm::TorqueToPwm(const Calibration& c) : deadband_(c.torque_deadband) {
  if (c.segments.empty()) throw std::runtime_error("segments: empty");
  for (std::size_t i = 0; i < c.segments.size(); ++i) {
    tables_.push_back(
        {build(c.segments[i].a, "a", static_cast<int>(i)), build(c.segments[i].b, "b", static_cast<int>(i))});
  }
}

double TorqueToPwm::invert(const Table& t, double tau) noexcept {
  if (tau <= t.tau.front()) return t.duty_min;
  if (tau >= t.tau.back()) return t.duty_at_max;  // clamp: the compartment cannot do more
  const auto it = std::lower_bound(t.tau.begin(), t.tau.end(), tau);
  const int k = static_cast<int>(it - t.tau.begin());
  const double step = (t.duty_max - t.duty_min) / (kTable - 1);
  const double lo = t.tau[k - 1], hi = t.tau[k];
  const double frac = hi > lo ? (tau - lo) / (hi - lo) : 0.0;
  return t.duty_min + (k - 1 + frac) * step;
}

double TorqueToPwm::forward(const Table& t, double duty) noexcept {
  if (duty < t.duty_min) return 0.0;
  const double step = (t.duty_max - t.duty_min) / (kTable - 1);
  const double x = std::min((duty - t.duty_min) / step, static_cast<double>(kTable - 1));
  const int k = std::min(static_cast<int>(x), kTable - 2);
  return t.tau[k] + (x - k) * (t.tau[k + 1] - t.tau[k]);
}

double TorqueToPwm::duty(int segment, double tau) const noexcept {
  if (segment < 0 || segment >= segments() || !std::isfinite(tau) || std::abs(tau) <= deadband_) return 0.0;
  const auto& pair = tables_[static_cast<std::size_t>(segment)];
  return tau > 0 ? invert(pair[0], tau) : -invert(pair[1], -tau);
}

double TorqueToPwm::torque(int segment, double duty) const noexcept {
  if (segment < 0 || segment >= segments() || duty == 0.0) return 0.0;
  const auto& pair = tables_[static_cast<std::size_t>(segment)];
  return duty > 0 ? forward(pair[0], duty) : -forward(pair[1], -duty);
}

double TorqueToPwm::max_torque(int segment, bool compartment_a) const noexcept {
  if (segment < 0 || segment >= segments()) return 0.0;
  return tables_[static_cast<std::size_t>(segment)][compartment_a ? 0 : 1].tau.back();
}

}  // namespace teleop::bridge
