// Vendor dispatch for the capture readers.
#include "teleop/transport/raw_capture.hpp"

namespace teleop::transport {

std::unique_ptr<CaptureParticipant> make_capture_participant(const ParticipantOptions& o) {
  return o.vendor == Vendor::fastdds ? detail::make_fastdds_capture(o) : detail::make_cyclonedds_capture(o);
}

}  // namespace teleop::transport
