#include "teleop/input/device_setup.hpp"

#include <libevdev/libevdev.h>

#include <stdexcept>

namespace teleop::input {

namespace {

struct Named {
  std::string name;
  double sign = 1.0;
};

Named split_sign(const std::string& s) {
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) return {s.substr(1), s[0] == '-' ? -1.0 : 1.0};
  return {s, 1.0};
}

// The spacemouse's or gamepad's axis map and engage button.
template <class Fail>
void map_device_axes(const sim::InputSpec& spec, DeviceKind kind, int n, DeviceSetup& d, const Fail& fail) {
  const sim::DeviceMapSpec& map = kind == DeviceKind::spacemouse ? spec.spacemouse : spec.gamepad;
  const std::string dev = kind == DeviceKind::spacemouse ? "spacemouse" : "gamepad";
  d.full_scale = map.full_scale;
  ShaperConfig& c = d.shaper;
  if (static_cast<int>(map.axes.size()) < n)
    fail(dev + ".axes", "expected at least " + std::to_string(n) + " entries (one per task axis), got " +
                            std::to_string(map.axes.size()));
  for (int i = 0; i < n; ++i) {
    const Named a = split_sign(map.axes[static_cast<std::size_t>(i)]);
    AxisRoute& r = c.routes[static_cast<std::size_t>(i)];
    r.sign = a.sign;
    if (a.name == "none") {
      r.slot = -1;
      continue;
    }
    if (kind == DeviceKind::spacemouse) {
      for (int s = 0; s < 6; ++s)
        if (a.name == kSpacemouseAxes[s]) r.slot = s;
      if (r.slot < 0) fail(dev + ".axes", "unknown axis '" + a.name + "' (known: x y z rx ry rz none)");
    } else {
      const int code = libevdev_event_code_from_name(EV_ABS, a.name.c_str());
      if (code < 0) fail(dev + ".axes", "unknown axis '" + a.name + "' (an EV_ABS code name such as ABS_X, ABS_RY)");
      d.abs_codes.push_back(static_cast<unsigned>(code));
      r.slot = static_cast<int>(d.abs_codes.size()) - 1;
      if (r.slot >= kMaxAxes) fail(dev + ".axes", "at most " + std::to_string(kMaxAxes) + " axes");
    }
  }
  if (kind == DeviceKind::spacemouse) {
    try {
      std::size_t used = 0;
      c.engage_bit = std::stoi(map.engage_button, &used);
      if (used != map.engage_button.size()) throw std::invalid_argument("trailing characters");
    } catch (const std::exception&) {
      fail(dev + ".engage_button", "expected a button number (0, 1, ...), got '" + map.engage_button + "'");
    }
    if (c.engage_bit < 0 || c.engage_bit > 31) fail(dev + ".engage_button", "button number must be in 0..31");
    if (!(d.full_scale > 0.0)) fail(dev + ".full_scale", "must be > 0 (raw count at full deflection, e.g. 350)");
  } else {
    const int code = libevdev_event_code_from_name(EV_KEY, map.engage_button.c_str());
    if (code < 0)
      fail(dev + ".engage_button", "unknown button '" + map.engage_button + "' (an EV_KEY name such as BTN_TL)");
    d.key_codes.push_back(static_cast<unsigned>(code));
    c.engage_bit = 0;
  }
}

}  // namespace

DeviceSetup resolve_device(const sim::InputSpec& spec, DeviceKind kind, const model::VecX& X0,
                           const std::string& where) {
  auto fail = [&](const std::string& key, const std::string& why) {
    throw std::invalid_argument(where + "." + key + ": " + why);
  };
  const int n = static_cast<int>(X0.size());
  DeviceSetup d;
  d.kind = kind;
  ShaperConfig& c = d.shaper;
  c.kind = spec.command == "force" ? CommandKind::force : CommandKind::target;
  c.task_dim = n;
  c.scale = spec.scale;
  c.dead_band = spec.dead_band;
  c.rate_max = spec.rate_max;
  c.silence_timeout_s = spec.silence_timeout_s;
  c.blend_s = spec.blend_s;
  if (kind == DeviceKind::browser) {
    // The page sends a position: no axes, scale or dead band; the dead-man is bit 0.
    if (c.kind != CommandKind::target) fail("command", "--input browser drags a target: expected target, got force");
    c.absolute = true;
    c.engage_bit = 0;
  } else {
    map_device_axes(spec, kind, n, d, fail);
  }
  if (spec.workspace_min.empty()) {
    c.workspace_min = X0.array() - spec.workspace_half_m;
    c.workspace_max = X0.array() + spec.workspace_half_m;
  } else {
    if (static_cast<int>(spec.workspace_min.size()) != n)
      fail("workspace_min",
           "expected " + std::to_string(n) + " entries, got " + std::to_string(spec.workspace_min.size()));
    c.workspace_min = model::VecX::Zero(n);
    c.workspace_max = model::VecX::Zero(n);
    for (int i = 0; i < n; ++i) {
      c.workspace_min[i] = spec.workspace_min[static_cast<std::size_t>(i)];
      c.workspace_max[i] = spec.workspace_max[static_cast<std::size_t>(i)];
      if (!(c.workspace_max[i] > c.workspace_min[i]))
        fail("workspace_max", "must be above workspace_min on every axis");
    }
  }
  return d;
}

}  // namespace teleop::input
