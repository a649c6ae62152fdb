#include "teleop/input/gamepad_mapping.hpp"

#include <algorithm>
#include <stdexcept>

namespace teleop::input {

GamepadMapping::GamepadMapping(std::vector<unsigned> abs_codes, std::vector<AbsRange> ranges,
                               std::vector<unsigned> key_codes, double full_scale)
    : abs_codes_(std::move(abs_codes)), key_codes_(std::move(key_codes)) {
  if (ranges.size() != abs_codes_.size())
    throw std::invalid_argument("wrong argument size: expected " + std::to_string(abs_codes_.size()) + " ranges, got " +
                                std::to_string(ranges.size()));
  if (abs_codes_.size() > static_cast<std::size_t>(kMaxAxes) || key_codes_.size() > 32)
    throw std::invalid_argument("too many axes or buttons for a DeviceSample");
  for (const AbsRange& r : ranges) {
    if (r.maximum <= r.minimum) throw std::invalid_argument("axis range with maximum <= minimum");
    centre_.push_back(0.5 * (static_cast<double>(r.minimum) + r.maximum));
    half_.push_back(full_scale > 0.0 ? full_scale : 0.5 * (static_cast<double>(r.maximum) - r.minimum));
  }
}

bool GamepadMapping::apply(const input_event& ev) noexcept {
  if (ev.type == EV_SYN) {
    if (ev.code == SYN_DROPPED) {
      dropping_ = true;
      pending_ = frame_;
      return false;
    }
    if (ev.code != SYN_REPORT) return false;
    if (dropping_) {  // the partial frame before the drop is gone; the next one starts clean
      dropping_ = false;
      pending_ = frame_;
      return false;
    }
    frame_ = pending_;
    return true;
  }
  if (dropping_) return false;
  if (ev.type == EV_ABS || ev.type == EV_KEY) ++pending_.events;
  if (ev.type == EV_ABS) {
    for (std::size_t i = 0; i < abs_codes_.size(); ++i)
      if (abs_codes_[i] == ev.code)
        pending_.axes[i] = static_cast<float>(std::clamp((ev.value - centre_[i]) / half_[i], -1.0, 1.0));
  } else if (ev.type == EV_KEY) {
    for (std::size_t i = 0; i < key_codes_.size(); ++i)
      if (key_codes_[i] == ev.code) {
        const std::uint32_t bit = 1u << i;
        // value 2 is autorepeat: still held
        pending_.buttons = ev.value != 0 ? (pending_.buttons | bit) : (pending_.buttons & ~bit);
      }
  }
  return false;
}

void GamepadMapping::reset() noexcept {
  const std::uint64_t events = frame_.events;
  frame_ = DeviceSample{};
  frame_.events = events;
  pending_ = frame_;
  dropping_ = false;
}

}  // namespace teleop::input
