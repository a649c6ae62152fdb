// Readers that hand out each sample's serialized bytes exactly as they arrived (the CDR payload
// with its 4-byte encapsulation header, never decoded and re-encoded), with the writer's source
// timestamp: what teleop_record writes into MCAP. Plus decoding of such bytes into the plain
// structs with the CDR code the transport itself uses (fastddsgen's), for tests and exports.
#pragma once

#include "teleop/transport/detail/backend.hpp"
#include "teleop/transport/qos.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

namespace teleop::transport {

using WireType = detail::MessageType;

// The registered DDS type name, e.g. "teleop::msg::dds_::TaskSpaceState_" (both vendors).
[[nodiscard]] const char* wire_type_name(WireType t) noexcept;
// Upper bound of one serialized sample of `t`, encapsulation header included (all types are bounded).
[[nodiscard]] std::size_t max_serialized_size(WireType t) noexcept;

struct CapturedSample {
  std::span<const std::uint8_t> cdr;  // valid during the callback only
  std::int64_t source_time_ns{-1};    // DDS source timestamp (the writer's wall clock); -1 when absent
  std::uint64_t writer_id{0};
};
// Runs on a vendor thread per sample: copy what is needed and return, never block.
using CaptureCallback = std::function<void(const CapturedSample&)>;

class CaptureReader {
 public:
  virtual ~CaptureReader() = default;  // no callback runs after the destructor returns
  [[nodiscard]] std::int32_t matched() const noexcept { return matched_.load(std::memory_order_acquire); }
  // Samples the vendor reported lost (DDS SAMPLE_LOST), and samples larger than the type's bound.
  [[nodiscard]] std::uint64_t samples_lost() const noexcept { return lost_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t oversize() const noexcept { return oversize_.load(std::memory_order_relaxed); }

 protected:
  std::atomic<std::int32_t> matched_{0};
  std::atomic<std::uint64_t> lost_{0};
  std::atomic<std::uint64_t> oversize_{0};
};

class CaptureParticipant {
 public:
  virtual ~CaptureParticipant() = default;
  // A reader of `topic` registered under the type name of `type`, so it matches the nodes' writers.
  // Throws TransportError when the vendor refuses.
  [[nodiscard]] virtual std::unique_ptr<CaptureReader> make_reader(WireType type, const std::string& topic,
                                                                   const TopicQos& qos, CaptureCallback cb) = 0;
};

// Same participant set-up as Participant (Cyclone ParticipantIndex auto, Fast DDS UDP only unless
// TELEOP_FASTDDS_SHM=1 or a profile file). Throws TransportError.
[[nodiscard]] std::unique_ptr<CaptureParticipant> make_capture_participant(const ParticipantOptions& o);

// Decodes XCDR1 bytes (encapsulation header first, either endianness) into the plain struct.
// False when the bytes are cut short or malformed.
[[nodiscard]] bool decode_cdr(std::span<const std::uint8_t> cdr, TaskSpaceState& out) noexcept;
[[nodiscard]] bool decode_cdr(std::span<const std::uint8_t> cdr, SessionAnnounce& out) noexcept;
[[nodiscard]] bool decode_cdr(std::span<const std::uint8_t> cdr, MonitorReport& out) noexcept;
[[nodiscard]] bool decode_cdr(std::span<const std::uint8_t> cdr, ClockSync& out) noexcept;
[[nodiscard]] bool decode_cdr(std::span<const std::uint8_t> cdr, OperatorCommand& out) noexcept;

namespace detail {
std::unique_ptr<CaptureParticipant> make_fastdds_capture(const ParticipantOptions& o);
std::unique_ptr<CaptureParticipant> make_cyclonedds_capture(const ParticipantOptions& o);
}  // namespace detail

}  // namespace teleop::transport
