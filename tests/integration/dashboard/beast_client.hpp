// A small synchronous Boost.Beast client for the dashboard tests: one HTTP GET, and a WebSocket
// that reads whole messages (text or binary). Blocking; the ctest timeout bounds a hang.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace teleop::test {

struct HttpReply {
  int status{0};
  std::string content_type;
  std::string body;
};

[[nodiscard]] HttpReply http_get(std::uint16_t port, const std::string& target);

struct WsMessage {
  bool binary{false};
  std::string data;
};

class WsClient {
 public:
  // Connects to ws://127.0.0.1:port/target, asking for `subprotocol` when it is not empty.
  WsClient(std::uint16_t port, const std::string& target, const std::string& subprotocol);
  ~WsClient();
  [[nodiscard]] const std::string& chosen_subprotocol() const noexcept { return chosen_; }
  [[nodiscard]] WsMessage read();
  void send_text(const std::string& text);
  void send_binary(const std::string& bytes);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string chosen_;
};

}  // namespace teleop::test
