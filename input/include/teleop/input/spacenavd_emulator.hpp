// An emulated spacenavd for tests and demos without a 3-D mouse: it listens on an AF_UNIX
// socket and speaks spacenavd's client protocol byte for byte (the v0 -> v1 protocol change
// request, 32-byte v1 requests and responses, 32-byte events of eight int32), so libspnav
// connects to it as to the real daemon. Not real-time; every call is thread-safe.
#pragma once

#include <array>
#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace teleop::input {

class SpacenavdEmulator {
 public:
  // Binds `socket_path` (an old file there is replaced). max_protocol 0 plays a pre-1.0
  // daemon that ignores the protocol change request. Throws std::runtime_error.
  explicit SpacenavdEmulator(std::string socket_path, int max_protocol = 1);
  ~SpacenavdEmulator();
  SpacenavdEmulator(const SpacenavdEmulator&) = delete;
  SpacenavdEmulator& operator=(const SpacenavdEmulator&) = delete;

  // Events to every client whose event mask takes them, as spacenavd's send_uevent writes them.
  void motion(const std::array<int, 6>& xyz_rxryrz, int period_ms = 16);
  void button(int bnum, bool press);
  void device(bool added);  // the daemon's device was plugged in / removed
  // Closes every client connection (the daemon restarted); the socket keeps listening.
  void drop_clients();
  // Clients that finished the protocol handshake (v1), and the name the last one set.
  [[nodiscard]] int clients() const;
  [[nodiscard]] std::string last_client_name() const;
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  struct Client {
    int fd = -1;
    int proto = 0;
    bool handshaken = false;
    unsigned evmask = 0;
    std::vector<unsigned char> buf;
  };
  void run();
  void serve(Client& c);
  void send_event(const std::array<int, 8>& data, unsigned mask_bit);
  void answer(Client& c, std::array<int, 8> rr, int status);

  std::string path_;
  int max_proto_;
  int listen_fd_ = -1;
  int wake_[2] = {-1, -1};
  mutable std::mutex mu_;
  std::vector<Client> clients_;
  std::string last_name_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace teleop::input
