// What the web page shows: the samples decimated into frames (one every 1/rate s) of tips,
// delayed references, sync error, storage functions against their bounds, supervisor modes,
// one-way delays and loss per direction, and the senders' loop jitter. Fed on the server thread.
//
// With two sources the first is the leader's domain and the second the follower's (as
// teleop_delay joins them): a side's tip is its own state on its own domain, its delayed reference
// the peer's state as it arrived on that domain. With one source there are no references.
#pragma once

#include "capture.hpp"

#include "teleop/transport/messages.hpp"

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace teleop::dashboard {

// Which of the recent seqs of a stream arrived (8 s at 1 kHz): enough to pair a relayed stream
// with its sender's own, which runs ahead of it by the link's delay.
struct SeqRing {
  static constexpr std::uint64_t kSize = 8192;
  std::vector<std::uint64_t> slot;
  void mark(std::uint64_t seq) {
    if (slot.empty()) slot.assign(kSize, UINT64_MAX);
    slot[seq % kSize] = seq;
  }
  [[nodiscard]] bool has(std::uint64_t seq) const { return !slot.empty() && slot[seq % kSize] == seq; }
};

// Per stream, between two frames.
struct StreamWindow {
  std::uint64_t count{0};
  double delay_sum_s{0.0};  // receive time - the sender's stamp
  double delay_min_s{0.0};
  double delay_max_s{0.0};
};

struct StateStream {
  bool have{false};
  transport::TaskSpaceState last;
  std::uint64_t total{0};
  std::uint64_t first_seq{0};
  std::uint64_t missed_at_frame{0};  // missed ticks at the previous frame
  SeqRing seen;
  StreamWindow window;
};

// Samples of one direction: on the sender's domain (sent) against the receiver's (got), both
// counted over the seqs up to the last one the receiver got. Seqs more than half a ring behind
// are settled into the totals, so a frame scans at most that many.
struct LinkTally {
  bool started{false};
  std::uint64_t settled{0};
  std::int64_t sent{0}, got{0};
  std::int64_t sent_at_frame{0}, lost_at_frame{0};
};

struct MonitorStream {
  bool have{false};
  transport::MonitorReport last;
};

class LiveView {
 public:
  LiveView(const LiveCapture& capture, std::size_t history_frames);

  // Decodes a sample of one of our streams and updates its statistics; others are ignored.
  void on_sample(const Sample& s);
  // Closes the window: appends one frame stamped now.
  void make_frame(std::int64_t now_ns);
  // JSON of the frames with index > since (at most the history), plus counters and sources.
  [[nodiscard]] std::string json_since(std::int64_t since) const;
  [[nodiscard]] std::int64_t last_index() const noexcept { return next_index_ - 1; }

 private:
  struct Roles {  // channel indices, -1 when absent
    int leader_state{-1}, follower_state{-1}, leader_ref{-1}, follower_ref{-1};
    int leader_monitor{-1}, follower_monitor{-1};
  };

  const LiveCapture& capture_;
  std::size_t history_;
  Roles roles_;
  std::vector<StateStream> states_;  // per channel (used for state channels)
  LinkTally tally_lf_, tally_fl_;
  std::vector<MonitorStream> monitors_;                      // per channel (used for monitor channels)
  std::deque<std::pair<std::int64_t, std::string>> frames_;  // (index, JSON object)
  std::int64_t next_index_{1};
  std::int64_t start_ns_;
};

}  // namespace teleop::dashboard
