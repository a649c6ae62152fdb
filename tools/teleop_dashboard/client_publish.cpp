// clientPublish of the Foxglove protocol (see client_publish.hpp).
#include "client_publish.hpp"

#include "foxglove.hpp"
#include "teleop/transport/topics.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace teleop::dashboard::foxglove {

namespace {

constexpr const char* kNotEnabled =
    "clientPublish is not enabled: this dashboard only listens (start it with --allow-input, docs/dashboard.md)";

}  // namespace

std::optional<std::string> ClientPublish::advertise(const nlohmann::json& j) {
  if (!enabled_) return status(2, kNotEnabled);
  if (!j.contains("channels") || !j["channels"].is_array()) return status(2, "advertise without channels");
  std::string refused;
  for (const auto& c : j["channels"]) {
    if (!c.is_object() || !c.contains("id") || !c["id"].is_number_unsigned() || !c.contains("topic") ||
        !c["topic"].is_string() || !c.contains("encoding") || !c["encoding"].is_string()) {
      refused += " (malformed channel)";
      continue;
    }
    const std::string topic = c["topic"], encoding = c["encoding"];
    if (topic != transport::topics::kOperatorCommand || encoding != kCommandEncoding) {
      refused += " (" + topic + " as " + encoding + ": only " + transport::topics::kOperatorCommand + " as json)";
      continue;
    }
    channel_ = c["id"].get<std::uint32_t>();
  }
  if (!refused.empty()) return status(1, "advertise refused:" + refused);
  return std::nullopt;
}

std::optional<std::string> ClientPublish::unadvertise(const nlohmann::json& j) {
  if (!j.contains("channelIds") || !j["channelIds"].is_array()) return status(2, "unadvertise without channelIds");
  for (const auto& id : j["channelIds"])
    if (channel_ && id.is_number_unsigned() && id.get<std::uint32_t>() == *channel_) channel_.reset();
  return std::nullopt;
}

ClientPublish::Decoded ClientPublish::message(std::string_view frame) const {
  if (!enabled_) return {std::nullopt, status(2, kNotEnabled)};
  if (frame.size() < 5 || static_cast<std::uint8_t>(frame[0]) != kOpClientMessageData)
    return {std::nullopt,
            status(2, "binary frame: expected opcode 0x01 (client message data) and a uint32 channel id")};
  std::uint32_t channel = 0;
  for (int i = 0; i < 4; ++i) channel |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(frame[1 + i])) << (8 * i);
  if (!channel_ || channel != *channel_)
    return {std::nullopt, status(1, "message on channel " + std::to_string(channel) + ", which is not advertised")};
  std::string why;
  auto in = parse_input(frame.substr(5), why);
  if (!in) return {std::nullopt, status(1, "command refused: " + why)};
  return {in, std::nullopt};
}

std::optional<OperatorInput> parse_input(std::string_view json, std::string& why) {
  const nlohmann::json j = nlohmann::json::parse(json, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    why = "payload is not a JSON object";
    return std::nullopt;
  }
  if (!j.contains("engaged") || !j["engaged"].is_boolean()) {
    why = "\"engaged\" must be true or false";
    return std::nullopt;
  }
  if (!j.contains("target") || !j["target"].is_array() || j["target"].size() < 2 || j["target"].size() > 3) {
    why = "\"target\" must be an array of 2 or 3 numbers (m)";
    return std::nullopt;
  }
  OperatorInput in;
  in.engaged = j["engaged"].get<bool>();
  in.dim = static_cast<std::uint8_t>(j["target"].size());
  for (std::size_t i = 0; i < in.dim; ++i) {
    const auto& v = j["target"][i];
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      why = "\"target\" entries must be finite numbers";
      return std::nullopt;
    }
    in.target[i] = v.get<double>();
  }
  return in;
}

}  // namespace teleop::dashboard::foxglove
