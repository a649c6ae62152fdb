#include "teleop/input/spacemouse_reader.hpp"

// spnav_config.h enables the X11 half of spnav.h; this reader speaks only the AF_UNIX protocol.
#define SPNAV_CONFIG_H_
#include <poll.h>
#include <spnav.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

namespace teleop::input {

namespace {
std::atomic<bool> g_in_use{false};
}

SpacemouseReader::SpacemouseReader(ReaderOptions o, double full_scale)
    : DeviceReader(std::move(o)), full_scale_(full_scale) {
  if (g_in_use.exchange(true)) throw std::runtime_error("spacemouse: libspnav allows one connection per process");
  // libspnav 1.0 reads the socket path from SPNAV_SOCKET first (then /etc/spnavrc, then
  // /var/run/spnav.sock), so a non-default daemon needs no mount namespace.
  if (!opt_.device.empty()) setenv("SPNAV_SOCKET", opt_.device.c_str(), 1);
  start();
}

SpacemouseReader::~SpacemouseReader() {
  stop();
  g_in_use = false;
}

void SpacemouseReader::run() {
  DeviceSample s{};
  bool open = false;
  auto drop = [&] {
    if (open) spnav_close();
    open = false;
    s = DeviceSample{.events = s.events};  // centred, every button released
    publish(s);
  };
  while (!stopping()) {
    if (!open) {
      if (spnav_open() == -1) {
        drop();
        std::this_thread::sleep_for(std::chrono::milliseconds(opt_.retry_ms));
        continue;
      }
      open = true;
      if (spnav_protocol() >= 1) {
        spnav_client_name("teleop_leader");
        spnav_evmask(SPNAV_EVMASK_INPUT | SPNAV_EVMASK_DEV);
      }
      note_connect();
      s.connected = true;
      publish(s);
    }
    pollfd p{spnav_fd(), POLLIN, 0};
    const int r = poll(&p, 1, opt_.heartbeat_ms);
    if (r > 0) {
      // spnav_poll_event answers 0 both for "nothing" and for end of stream: peek to tell.
      char c = 0;
      const ssize_t k = recv(p.fd, &c, 1, MSG_PEEK | MSG_DONTWAIT);
      if (k == 0 || (k < 0 && errno != EAGAIN && errno != EINTR)) {
        drop();
        std::this_thread::sleep_for(std::chrono::milliseconds(opt_.retry_ms));
        continue;
      }
      spnav_event ev{};
      while (spnav_poll_event(&ev) != 0) {
        ++s.events;
        if (ev.type == SPNAV_EVENT_MOTION) {
          const int raw[6] = {ev.motion.x, ev.motion.y, ev.motion.z, ev.motion.rx, ev.motion.ry, ev.motion.rz};
          for (int i = 0; i < 6; ++i) s.axes[i] = static_cast<float>(std::clamp(raw[i] / full_scale_, -1.0, 1.0));
        } else if (ev.type == SPNAV_EVENT_BUTTON) {
          if (ev.button.bnum >= 0 && ev.button.bnum < 32) {
            const std::uint32_t bit = 1u << ev.button.bnum;
            s.buttons = ev.button.press ? (s.buttons | bit) : (s.buttons & ~bit);
          }
        } else if (ev.type == SPNAV_EVENT_DEV) {
          // spacenavd stays up when the device is unplugged: that is a disconnect too.
          s.connected = ev.dev.op == SPNAV_DEV_ADD;
          if (!s.connected) {
            std::fill(std::begin(s.axes), std::end(s.axes), 0.0f);
            s.buttons = 0;
          }
        }
      }
    } else if (r < 0 && errno != EINTR) {
      drop();
      continue;
    }
    publish(s);
  }
  if (open) spnav_close();
}

}  // namespace teleop::input
