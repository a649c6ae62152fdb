#include "teleop/input/gamepad_reader.hpp"

#include <fcntl.h>
#include <libevdev/libevdev.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <thread>

#include "teleop/input/gamepad_mapping.hpp"

namespace teleop::input {

GamepadReader::GamepadReader(ReaderOptions o, DeviceSetup setup)
    : DeviceReader(std::move(o)), setup_(std::move(setup)) {
  if (opt_.device.empty()) throw std::runtime_error("gamepad: --input-device /dev/input/eventN is required");
  start();
}

GamepadReader::~GamepadReader() { stop(); }

void GamepadReader::run() {
  int fd = -1;
  libevdev* dev = nullptr;
  std::optional<GamepadMapping> map;
  auto drop = [&] {
    if (dev) libevdev_free(dev);
    if (fd >= 0) close(fd);
    dev = nullptr;
    fd = -1;
    if (map) map->reset();  // centred, every button released
    DeviceSample s = map ? map->frame() : DeviceSample{};
    s.connected = false;
    publish(s);
  };
  while (!stopping()) {
    if (dev == nullptr) {
      fd = open(opt_.device.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
      if (fd < 0 || libevdev_new_from_fd(fd, &dev) < 0) {
        dev = nullptr;
        drop();
        std::this_thread::sleep_for(std::chrono::milliseconds(opt_.retry_ms));
        continue;
      }
      std::vector<AbsRange> ranges;
      for (unsigned code : setup_.abs_codes) {
        const input_absinfo* ai = libevdev_get_abs_info(dev, code);
        ranges.push_back(ai && ai->maximum > ai->minimum ? AbsRange{ai->minimum, ai->maximum} : AbsRange{});
      }
      map.emplace(setup_.abs_codes, ranges, setup_.key_codes, setup_.full_scale);
      // The state the device reports now, so a stick already deflected is not read as centred.
      for (std::size_t i = 0; i < setup_.abs_codes.size(); ++i)
        if (libevdev_has_event_code(dev, EV_ABS, setup_.abs_codes[i]))
          map->apply(input_event{{},
                                 EV_ABS,
                                 static_cast<__u16>(setup_.abs_codes[i]),
                                 libevdev_get_event_value(dev, EV_ABS, setup_.abs_codes[i])});
      for (unsigned code : setup_.key_codes)
        map->apply(input_event{{}, EV_KEY, static_cast<__u16>(code), libevdev_get_event_value(dev, EV_KEY, code)});
      map->apply(input_event{{}, EV_SYN, SYN_REPORT, 0});
      note_connect();
      DeviceSample s = map->frame();
      s.connected = true;
      publish(s);
    }
    pollfd p{fd, POLLIN, 0};
    const int r = poll(&p, 1, opt_.heartbeat_ms);
    if (r < 0 && errno != EINTR) {
      drop();
      continue;
    }
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
      drop();
      continue;
    }
    bool gone = false;
    for (;;) {
      input_event ev{};
      int rc = libevdev_next_event(dev, LIBEVDEV_READ_FLAG_NORMAL, &ev);
      if (rc == LIBEVDEV_READ_STATUS_SYNC) {
        // Events were dropped: the partial frame is void, and libevdev replays the device's
        // current state as sync events (the raw-stream rule of GamepadMapping does not apply).
        map->apply(input_event{{}, EV_SYN, SYN_DROPPED, 0});
        map->apply(input_event{{}, EV_SYN, SYN_REPORT, 0});
        while (libevdev_next_event(dev, LIBEVDEV_READ_FLAG_SYNC, &ev) == LIBEVDEV_READ_STATUS_SYNC) map->apply(ev);
        map->apply(input_event{{}, EV_SYN, SYN_REPORT, 0});
        continue;
      }
      if (rc == LIBEVDEV_READ_STATUS_SUCCESS) {
        map->apply(ev);
        continue;
      }
      gone = rc != -EAGAIN && rc != -EINTR;  // -ENODEV: unplugged
      break;
    }
    if (gone) {
      drop();
      continue;
    }
    DeviceSample s = map->frame();
    s.connected = true;
    publish(s);
  }
  if (dev) libevdev_free(dev);
  if (fd >= 0) close(fd);
}

}  // namespace teleop::input
