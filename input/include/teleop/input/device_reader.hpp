// A device's own thread: it reads the device (blocking I/O, reconnects, allocates as it
// likes) and publishes its whole state into a lock-free slot, at every event and at least
// every heartbeat, so the loop can tell a quiet device from a dead thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "teleop/input/device_sample.hpp"
#include "teleop/input/device_setup.hpp"
#include "teleop/runtime/latest_slot.hpp"
#include "teleop/transport/detail/backend.hpp"
#include "teleop/transport/qos.hpp"

namespace teleop::input {

// --input browser: where the dashboard's commands arrive (the leader's own vendor and domain).
struct BrowserLink {
  transport::Vendor vendor{transport::Vendor::fastdds};
  int domain = 0;
  transport::TopicQos qos;  // class command
  double max_age_s = 0.5;   // a command stamped longer ago (or this far ahead) is stale
  double max_abs_m = 10.0;  // |target| beyond this is out of range (no arm reaches it)
};

struct ReaderOptions {
  std::string device;     // spacemouse: spacenavd socket (empty: libspnav's own search); gamepad: /dev/input/eventN
  int heartbeat_ms = 10;  // a sample at least this often while the thread runs
  int retry_ms = 200;     // reconnect attempts while the device is gone
};

class DeviceReader {
 public:
  virtual ~DeviceReader();
  DeviceReader(const DeviceReader&) = delete;
  DeviceReader& operator=(const DeviceReader&) = delete;

  [[nodiscard]] runtime::LatestSlot<DeviceSample>& slot() noexcept { return slot_; }
  [[nodiscard]] virtual const char* kind() const noexcept = 0;
  [[nodiscard]] std::uint64_t published() const noexcept { return published_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t connects() const noexcept { return connects_.load(std::memory_order_relaxed); }
  [[nodiscard]] bool connected() const noexcept { return connected_.load(std::memory_order_relaxed); }

 protected:
  explicit DeviceReader(ReaderOptions o) : opt_(std::move(o)) {}
  // Derived constructors call start() last; the destructor of the derived class calls stop().
  void start();
  void stop() noexcept;
  // The thread body; returns when stopping() is true.
  virtual void run() = 0;
  [[nodiscard]] bool stopping() const noexcept { return stop_.load(std::memory_order_acquire); }
  void publish(DeviceSample s) noexcept;
  void note_connect() noexcept { connects_.fetch_add(1, std::memory_order_relaxed); }

  ReaderOptions opt_;

 private:
  runtime::LatestSlot<DeviceSample> slot_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> published_{0}, connects_{0};
  std::atomic<bool> connected_{false};
  std::uint64_t seq_ = 0;
  std::thread thread_;
};

// The reader of a resolved device (spacemouse: libspnav; gamepad: libevdev; browser: DDS).
// Throws std::runtime_error only for what reconnecting cannot fix (e.g. a second spacemouse
// reader, DDS refusing the reader).
// `browser` is read for DeviceKind::browser only.
[[nodiscard]] std::unique_ptr<DeviceReader> open_device_reader(const DeviceSetup& setup, ReaderOptions o,
                                                               const BrowserLink& browser = {});

}  // namespace teleop::input
