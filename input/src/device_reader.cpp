#include "teleop/input/device_reader.hpp"

#include <time.h>

#include "teleop/input/browser_reader.hpp"
#include "teleop/input/gamepad_reader.hpp"
#include "teleop/input/spacemouse_reader.hpp"

namespace teleop::input {

DeviceReader::~DeviceReader() { stop(); }

void DeviceReader::start() {
  thread_ = std::thread([this] { run(); });
}

void DeviceReader::stop() noexcept {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

void DeviceReader::publish(DeviceSample s) noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  s.seq = ++seq_;
  s.connection = static_cast<std::uint32_t>(connects_.load(std::memory_order_relaxed));
  s.stamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
  slot_.publish(s);
  connected_.store(s.connected, std::memory_order_relaxed);
  published_.fetch_add(1, std::memory_order_relaxed);
}

std::unique_ptr<DeviceReader> open_device_reader(const DeviceSetup& setup, ReaderOptions o,
                                                 const BrowserLink& browser) {
  if (setup.kind == DeviceKind::spacemouse) return std::make_unique<SpacemouseReader>(std::move(o), setup.full_scale);
  if (setup.kind == DeviceKind::browser)
    return std::make_unique<BrowserReader>(std::move(o), browser, setup.shaper.task_dim);
  return std::make_unique<GamepadReader>(std::move(o), setup);
}

}  // namespace teleop::input
