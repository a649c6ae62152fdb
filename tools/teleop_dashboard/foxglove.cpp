// Foxglove WebSocket protocol v1 messages (see foxglove.hpp).
#include "foxglove.hpp"

#include "teleop_idl_text.hpp"

#include <nlohmann/json.hpp>

namespace teleop::dashboard::foxglove {

std::string server_info(const std::string& session_id, bool client_publish) {
  nlohmann::json j;
  j["op"] = "serverInfo";
  j["name"] = "teleop_dashboard";
  // Subscribe always; publishing (one topic, the operator's command) only with --allow-input.
  j["capabilities"] = client_publish ? nlohmann::json::array({"clientPublish"}) : nlohmann::json::array();
  if (client_publish) j["supportedEncodings"] = nlohmann::json::array({kCommandEncoding});
  j["metadata"] = {{"idl", "idl/teleop.idl"}, {"log_time", "CLOCK_REALTIME at the dashboard's listener"}};
  j["sessionId"] = session_id;
  return j.dump();
}

std::string advertise(const std::vector<std::unique_ptr<Channel>>& channels) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& ch : channels) {
    list.push_back({{"id", ch->id},
                    {"topic", ch->topic},
                    {"encoding", "cdr"},
                    {"schemaName", transport::wire_type_name(ch->spec.type)},
                    {"schema", record_tool::kTeleopIdl},
                    {"schemaEncoding", "omgidl"}});
  }
  return nlohmann::json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string status(int level, const std::string& message) {
  return nlohmann::json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

std::string message_data(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                         std::span<const std::uint8_t> payload) {
  std::string f(1 + 4 + 8 + payload.size(), '\0');
  f[0] = static_cast<char>(kOpMessageData);
  for (int i = 0; i < 4; ++i) f[1 + i] = static_cast<char>((subscription_id >> (8 * i)) & 0xffu);
  for (int i = 0; i < 8; ++i) f[5 + i] = static_cast<char>((log_time_ns >> (8 * i)) & 0xffu);
  for (std::size_t i = 0; i < payload.size(); ++i) f[13 + i] = static_cast<char>(payload[i]);
  return f;
}

std::optional<std::string> apply_client_message(const std::string& text, Subscriptions& subs, std::size_t channel_count,
                                                ClientPublish& publish) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string())
    return status(2, "not a JSON object with a string \"op\"");
  const std::string op = j["op"];
  std::string refused;
  if (op == "subscribe") {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array())
      return status(2, "subscribe without subscriptions");
    for (const auto& s : j["subscriptions"]) {
      if (!s.contains("id") || !s.contains("channelId") || !s["id"].is_number_unsigned() ||
          !s["channelId"].is_number_unsigned()) {
        refused += " (malformed subscription)";
        continue;
      }
      const auto id = s["id"].get<std::uint32_t>();
      const auto channel = s["channelId"].get<std::uint32_t>();
      if (channel == 0 || channel > channel_count) {
        refused += " (unknown channel " + std::to_string(channel) + ")";
      } else if (subs.contains(id)) {
        refused += " (subscription id " + std::to_string(id) + " in use)";
      } else {
        subs[id] = channel;
      }
    }
    if (!refused.empty()) return status(1, "subscribe refused:" + refused);
    return std::nullopt;
  }
  if (op == "unsubscribe") {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array())
      return status(2, "unsubscribe without subscriptionIds");
    for (const auto& id : j["subscriptionIds"])
      if (id.is_number_unsigned()) subs.erase(id.get<std::uint32_t>());
    return std::nullopt;
  }
  if (op == "advertise") return publish.advertise(j);
  if (op == "unadvertise") return publish.unadvertise(j);
  return status(
      1, "op \"" + op + "\" is not supported by this server (subscribe, unsubscribe; advertise with --allow-input)");
}

}  // namespace teleop::dashboard::foxglove
