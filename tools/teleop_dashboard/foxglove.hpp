// The Foxglove WebSocket protocol v1 (subprotocol "foxglove.websocket.v1"), server side: the JSON
// messages we send (serverInfo, advertise, status), the client requests we take (subscribe,
// unsubscribe; advertise and unadvertise with --allow-input, client_publish.hpp) and the binary
// Message Data frame. Pure functions: no sockets, no DDS.
#pragma once

#include "capture.hpp"
#include "client_publish.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace teleop::dashboard::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";
inline constexpr std::uint8_t kOpMessageData = 0x01;

// client_publish: the clientPublish capability (supportedEncodings json), --allow-input.
[[nodiscard]] std::string server_info(const std::string& session_id, bool client_publish);
// One advertise of every channel: encoding cdr, schemaEncoding omgidl, schema the IDL text.
[[nodiscard]] std::string advertise(const std::vector<std::unique_ptr<Channel>>& channels);
// level 0 info, 1 warning, 2 error.
[[nodiscard]] std::string status(int level, const std::string& message);

// opcode 0x01, uint32 subscription id, uint64 receive time (ns), payload; little endian.
[[nodiscard]] std::string message_data(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                                       std::span<const std::uint8_t> payload);

// A client's subscriptions: subscription id -> channel id.
using Subscriptions = std::map<std::uint32_t, std::uint32_t>;

// Applies one client text message to `subs` or `publish`. Returns a status message to send back
// when the request is refused or not understood (unknown op, unknown channel, reused id), else nullopt.
[[nodiscard]] std::optional<std::string> apply_client_message(const std::string& text, Subscriptions& subs,
                                                              std::size_t channel_count, ClientPublish& publish);

}  // namespace teleop::dashboard::foxglove
