// Vendor dispatch for the raw ping endpoints.
#include "teleop/transport/raw_ping.hpp"

namespace teleop::transport {

std::unique_ptr<RawPingEndpoint> make_raw_pinger(
    const RawPingOptions& o, std::function<void(std::uint64_t, std::int64_t, std::uint32_t)> on_reply) {
  return o.participant.vendor == Vendor::fastdds ? detail::make_fastdds_raw(o, false, std::move(on_reply))
                                                 : detail::make_cyclonedds_raw(o, false, std::move(on_reply));
}

std::unique_ptr<RawPingEndpoint> make_raw_ponger(const RawPingOptions& o) {
  return o.participant.vendor == Vendor::fastdds ? detail::make_fastdds_raw(o, true, {})
                                                 : detail::make_cyclonedds_raw(o, true, {});
}

}  // namespace teleop::transport
