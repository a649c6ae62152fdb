// NatNet client over UDP, unicast (NAT_CONNECT from the command socket, keep-alive about
// once a second, frames arrive on that socket) or multicast (data socket bound to 1511 with
// SO_REUSEADDR, joined to the group; commands still go from a separate socket). Frames are
// parsed with the stream version (SERVERINFO's, or the one a "Bitstream,M.m" request switched
// to) and stamped with the camera mid-exposure time on the host clock. open() and connect()
// are start-up calls that may allocate and throw (connect() also fetches the model
// definitions, whose parsing allocates); poll() neither allocates nor throws.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "teleop/bridge/clock_offset.hpp"
#include "teleop/bridge/natnet_modeldef.hpp"
#include "teleop/bridge/natnet_parser.hpp"
#include "teleop/bridge/serial_port.hpp"  // Clock

namespace teleop::bridge {

struct NatNetConfig {
  std::string server_address{"127.0.0.1"};
  std::string local_address{"0.0.0.0"};  // interface for multicast and the command socket
  bool multicast{false};
  std::string multicast_group{natnet::kDefaultMulticastGroup};
  std::uint16_t command_port{natnet::kCommandPort};
  std::uint16_t data_port{natnet::kDataPort};
  std::chrono::milliseconds keepalive_interval{1000};
  std::chrono::milliseconds connect_retry{1000};  // resend NAT_CONNECT until SERVERINFO
  // Used until SERVERINFO arrives (0.0 = drop frames until then). Must be supported or 0.0.
  natnet::Version assumed_version{0, 0, 0, 0};
  // Stream version to ask a 4.x server for with "Bitstream,M.m" after SERVERINFO, as the NatNet
  // SDK clients do (0.0 = take what the server streams). Unicast only; must be supported.
  natnet::Version requested_version{0, 0, 0, 0};
};

// The "Bitstream,M.m" exchange with the server.
enum class BitstreamState : std::uint8_t { kNotRequested, kPending, kAccepted, kRefused };

struct NatNetStats {
  std::uint32_t packets{0};
  std::uint32_t frames{0};
  std::uint32_t parse_errors{0};
  std::uint32_t frames_before_server_info{0};
  std::uint32_t frame_gaps{0};                 // frame-number jumps (dropped frames upstream)
  std::uint32_t model_definitions_ignored{0};  // MODELDEF arriving in poll(): parsed only in connect()
  std::int32_t bitstream_response{0};          // the code for our "Bitstream" request: 0 switched, -1 unrecognized
  // Re-handshakes: kRehandshakeAfter frames in a row that do not parse in the stream version
  // (Motive's streaming settings changed under us: it tells no client) make the client ask for
  // SERVERINFO again and take the version it names. version_changes: those that named another.
  std::uint32_t rehandshakes{0};
  std::uint32_t version_changes{0};
  natnet::ParseError last_error{natnet::ParseError::kOk};
};

// A parsed frame with its host-clock stamps.
struct StampedFrame {
  natnet::FrameOfData frame;
  Clock::time_point received{};
  double exposure_host_s{0};   // camera mid-exposure on the host clock (seconds since epoch of Clock)
  double latency_s{0};         // receive - mid-exposure, on the host clock
  bool exposure_valid{false};  // needs SERVERINFO (tick rate) and one offset sample
};

class NatNetClient {
 public:
  static constexpr std::uint32_t kRehandshakeAfter = 3;  // 25 ms of a 120 Hz stream

  explicit NatNetClient(NatNetConfig cfg);
  ~NatNetClient();
  NatNetClient(const NatNetClient&) = delete;
  NatNetClient& operator=(const NatNetClient&) = delete;

  // Throws std::runtime_error naming the failing call, or std::invalid_argument naming the
  // config field (an unsupported version, a bitstream request in multicast).
  void open();
  void close() noexcept;

  // Start-up, blocking until `deadline`: SERVERINFO, the requested bitstream switch, then (if
  // asked) the model definitions. Throws std::runtime_error naming the step that failed: no
  // server, switch refused, a stream version we do not parse, no or malformed MODELDEF.
  void connect(Clock::time_point deadline, bool want_model_definitions);

  // Receives every pending datagram (waiting at most `wait` for the first), sends
  // connect/keep-alive when due. Returns true when `out` holds a new frame (the newest).
  [[nodiscard]] bool poll(StampedFrame& out, std::chrono::milliseconds wait = std::chrono::milliseconds{0});

  [[nodiscard]] const std::optional<natnet::ServerInfo>& server_info() const noexcept { return server_info_; }
  [[nodiscard]] const NatNetStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const ClockOffsetEstimator& clock_offset() const noexcept { return offset_; }
  // What frames are parsed as (0.0 until SERVERINFO, unless assumed_version is set).
  [[nodiscard]] natnet::Version stream_version() const noexcept { return stream_; }
  [[nodiscard]] BitstreamState bitstream() const noexcept { return bitstream_; }
  [[nodiscard]] const natnet::ModelDefinitions& model_definitions() const noexcept { return model_defs_; }

 private:
  void send_command(std::uint16_t id, const void* payload, std::uint16_t bytes) noexcept;
  bool handle(const std::uint8_t* data, std::size_t n, Clock::time_point now, StampedFrame& out) noexcept;
  void on_server_info(const natnet::ServerInfo& info) noexcept;
  void on_response(const natnet::PacketView& pv) noexcept;
  void send_due(Clock::time_point now) noexcept;
  void send_bitstream_request() noexcept;
  bool poll_once(StampedFrame& out, std::chrono::milliseconds wait, bool startup);

  NatNetConfig cfg_;
  int command_fd_{-1};
  int data_fd_{-1};  // multicast only
  std::optional<natnet::ServerInfo> server_info_;
  natnet::Version stream_{};
  BitstreamState bitstream_{BitstreamState::kNotRequested};
  Clock::time_point last_bitstream_{};
  natnet::ModelDefinitions model_defs_;
  bool have_model_defs_{false};
  natnet::ParseError model_defs_error_{natnet::ParseError::kOk};
  NatNetStats stats_{};
  ClockOffsetEstimator offset_;
  Clock::time_point last_connect_{};
  Clock::time_point last_keepalive_{};
  bool sent_connect_{false};
  std::int32_t last_frame_number_{0};
  bool have_frame_{false};
  std::uint32_t frame_errors_in_row_{0};
  natnet::Version before_rehandshake_{};
  natnet::FrameOfData scratch_{};  // parsed here, copied out only when whole
  alignas(8) std::uint8_t buf_[65536];
};

[[nodiscard]] inline double to_seconds(Clock::time_point t) noexcept {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

}  // namespace teleop::bridge
