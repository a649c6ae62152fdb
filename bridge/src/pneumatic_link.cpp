#include "teleop/bridge/pneumatic_link.hpp"

#include <utility>

namespace teleop::bridge {

const char* to_string(LinkState s) noexcept {
  switch (s) {
    case LinkState::kDisconnected:
      return "disconnected";
    case LinkState::kAwaitingHello:
      return "awaiting-hello";
    case LinkState::kConfiguring:
      return "configuring";
    case LinkState::kReady:
      return "ready";
    case LinkState::kRejected:
      return "rejected";
  }
  return "?";
}

PneumaticLink::PneumaticLink(PneumaticConfig cfg) : cfg_(std::move(cfg)) {}

void PneumaticLink::disconnect() noexcept {
  port_.close();
  state_ = LinkState::kDisconnected;
}

void PneumaticLink::drop_connection() noexcept {
  ++stats_.unplugs;
  port_.close();
  state_ = LinkState::kDisconnected;
  telemetry_.valid = false;
}

LinkError PneumaticLink::send(tpu_message& m, Clock::time_point now) noexcept {
  if (!port_.is_open()) return LinkError::kNotReady;
  m.version = TPU_PROTOCOL_VERSION;
  m.seq = tx_seq_++;
  WireBuffer buf;
  const auto frame = encode(m, buf);
  if (frame.empty()) return LinkError::kInvalid;
  const IoResult r = port_.write_all(frame, now + cfg_.write_timeout);
  last_tx_ = now;
  switch (r.status) {
    case IoStatus::kOk:
      return LinkError::kOk;
    case IoStatus::kTimeout:
      ++stats_.write_timeouts;  // a torn frame is dropped by the board's CRC; next one resyncs
      return LinkError::kTimeout;
    case IoStatus::kUnplugged:
      drop_connection();
      return LinkError::kUnplugged;
    default:
      return LinkError::kIo;
  }
}

void PneumaticLink::send_configure(Clock::time_point now) noexcept {
  tpu_message m = make_message(TPU_CONFIGURE, 0);
  m.body.configure = cfg_.board;
  (void)send(m, now);
  if (port_.is_open()) {  // a write timeout is retried after ack_timeout
    configure_seq_ = m.seq;
    state_ = LinkState::kConfiguring;
    state_since_ = now;
  }
}

void PneumaticLink::handle(const tpu_message& m, Clock::time_point now) noexcept {
  switch (m.type) {
    case TPU_HELLO:
      ++stats_.hellos;
      if (state_ == LinkState::kReady || state_ == LinkState::kConfiguring) ++stats_.unexpected_resets;
      hello_ = m.body.hello;
      if (state_ != LinkState::kRejected) send_configure(now);  // a reset forgets the config
      return;
    case TPU_ACK:
      if (state_ == LinkState::kConfiguring && m.body.ack.type == TPU_CONFIGURE && m.body.ack.seq == configure_seq_) {
        state_ = LinkState::kReady;
        state_since_ = now;
      }
      return;
    case TPU_NACK:
      ++stats_.nacks;
      stats_.last_nack = m.body.ack;
      if (m.body.ack.type == TPU_CONFIGURE && m.body.ack.seq == configure_seq_) {
        state_ = LinkState::kRejected;
      }
      return;
    case TPU_TELEMETRY: {
      const tpu_telemetry& t = m.body.telemetry;
      telemetry_.valid = true;
      telemetry_.received = now;
      telemetry_.board_ms = t.board_ms;
      telemetry_.last_applied_seq = t.last_applied_seq;
      telemetry_.fault_bits = t.fault_bits;
      telemetry_.board_crc_errors = t.crc_errors;
      telemetry_.board_frame_errors = t.frame_errors;
      telemetry_.segments = t.count;
      for (std::uint8_t i = 0; i < t.count; ++i) telemetry_.duty[i] = duty_from_wire(t.duty[i]);
      for (std::uint8_t i = 0; i < 2 * t.count; ++i) telemetry_.pressure_kpa[i] = 0.1 * t.pressure[i];
      return;
    }
    default:
      return;  // host-bound types only; anything else is ignored
  }
}

void PneumaticLink::service(Clock::time_point now, std::chrono::milliseconds wait) {
  if (!port_.is_open()) {
    if (ever_tried_open_ && now - last_open_attempt_ < cfg_.reopen_interval) return;
    ever_tried_open_ = true;
    last_open_attempt_ = now;
    if (port_.open(cfg_.device, cfg_.baud) != IoStatus::kOk) return;
    ++stats_.opens;
    port_.flush_input();
    // A lone delimiter ends whatever noise the board's receiver holds, so our first frame
    // is not glued to it.
    static constexpr std::uint8_t kDelimiter[1] = {0x00};
    (void)port_.write_all(kDelimiter, now + cfg_.write_timeout);
    deframer_ = Deframer{};
    hello_.reset();
    telemetry_.valid = false;
    asked_hello_ = false;
    state_ = LinkState::kAwaitingHello;
    state_since_ = now;
  }

  std::uint8_t buf[256];
  Clock::time_point deadline = now + wait;
  for (int rounds = 0; rounds < 64 && port_.is_open(); ++rounds) {
    const IoResult r = port_.read_some(buf, deadline);
    deadline = now;  // only the first read waits
    if (r.status == IoStatus::kUnplugged) {
      drop_connection();
      return;
    }
    if (r.status != IoStatus::kOk) break;
    for (std::size_t i = 0; i < r.bytes; ++i) {
      tpu_message m;
      const DeframeResult d = deframer_.push(buf[i], m);
      if (d.kind == DeframeKind::kMessage) {
        ++stats_.frames_rx;
        handle(m, now);
        if (!port_.is_open()) return;
      }
    }
    if (r.bytes < sizeof(buf)) break;
  }
  stats_.crc_errors = deframer_.crc_errors();
  stats_.framing_errors = deframer_.framing_errors();
  stats_.parse_errors = deframer_.parse_errors();

  switch (state_) {
    case LinkState::kAwaitingHello:
      if (!asked_hello_ && now - state_since_ >= cfg_.get_hello_after) {
        // Boards without the DTR auto-reset (or emulators) never volunteer a hello.
        asked_hello_ = true;
        tpu_message m = make_message(TPU_GET_HELLO, 0);
        (void)send(m, now);
      } else if (now - state_since_ >= cfg_.hello_timeout) {
        port_.close();  // reopening resets the board again
        state_ = LinkState::kDisconnected;
      }
      break;
    case LinkState::kConfiguring:
      if (now - state_since_ >= cfg_.ack_timeout) send_configure(now);
      break;
    case LinkState::kReady:
      if (now - last_tx_ >= cfg_.heartbeat_interval) {
        tpu_message m = make_message(TPU_HEARTBEAT, 0);
        (void)send(m, now);
      }
      break;
    default:
      break;
  }
}

bool PneumaticLink::connect(Clock::time_point deadline) {
  while (Clock::now() < deadline) {
    service(Clock::now(), std::chrono::milliseconds{10});
    if (state_ == LinkState::kReady) return true;
    if (state_ == LinkState::kRejected) return false;
  }
  return state_ == LinkState::kReady;
}

LinkError PneumaticLink::send_duties(std::span<const double> duty, Clock::time_point now) noexcept {
  if (state_ != LinkState::kReady) return LinkError::kNotReady;
  if (duty.size() != cfg_.board.segments) return LinkError::kInvalid;
  tpu_message m = make_message(TPU_SET_DUTIES, 0);
  m.body.set_duties.count = cfg_.board.segments;
  for (std::size_t i = 0; i < duty.size(); ++i) m.body.set_duties.duty[i] = duty_to_wire(duty[i]);
  const LinkError e = send(m, now);
  if (e == LinkError::kOk) last_duty_seq_ = m.seq;
  return e;
}

LinkError PneumaticLink::vent_all(Clock::time_point now) noexcept {
  tpu_message m = make_message(TPU_VENT_ALL, 0);
  return send(m, now);
}

LinkError PneumaticLink::clear_fault(Clock::time_point now) noexcept {
  if (state_ != LinkState::kReady) return LinkError::kNotReady;
  tpu_message m = make_message(TPU_CLEAR_FAULT, 0);
  return send(m, now);
}

}  // namespace teleop::bridge
