// The Foxglove protocol's clientPublish capability as teleop_dashboard offers it (--allow-input):
// a client advertises the one channel it may publish on (rt/teleop/operator/command, encoding
// json) and sends Client Message Data frames (opcode 0x01, uint32 channel id, payload) whose
// payload is JSON {"target":[x,y] or [x,y,z],"engaged":true|false}. Our page uses exactly this,
// so Foxglove's and Lichtblick's own publish panels work the same way. Pure: no sockets, no DDS.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace teleop::dashboard::foxglove {

inline constexpr const char* kCommandEncoding = "json";
inline constexpr std::uint8_t kOpClientMessageData = 0x01;

// What one client message asks of the leader (the dashboard adds source, seq and stamp).
struct OperatorInput {
  std::array<double, 3> target{};
  std::uint8_t dim{0};  // 2 or 3: the length of "target"
  bool engaged{false};
};

class ClientPublish {
 public:
  explicit ClientPublish(bool enabled) : enabled_(enabled) {}

  // The client's advertise / unadvertise; a status message to send back when refused.
  [[nodiscard]] std::optional<std::string> advertise(const nlohmann::json& j);
  [[nodiscard]] std::optional<std::string> unadvertise(const nlohmann::json& j);

  // A binary frame of the client: the input it carries, or the status saying why not.
  struct Decoded {
    std::optional<OperatorInput> input;
    std::optional<std::string> status;
  };
  [[nodiscard]] Decoded message(std::string_view frame) const;

  [[nodiscard]] bool advertised() const noexcept { return channel_.has_value(); }
  void drop() noexcept { channel_.reset(); }

 private:
  bool enabled_;
  std::optional<std::uint32_t> channel_;  // the client's id of its command channel
};

// Exposed for the tests' client: {"target":[...],"engaged":b}; nullopt and `why` when malformed.
[[nodiscard]] std::optional<OperatorInput> parse_input(std::string_view json, std::string& why);

}  // namespace teleop::dashboard::foxglove
