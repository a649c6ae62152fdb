// The player of teleop_replay: which recorded channels go out (topic, side, source domain),
// the time window, and the publishing loop with the recorded timing (absolute deadlines on
// CLOCK_MONOTONIC), rate, loop passes, pause and single steps.
#pragma once

#include "teleop/record/mcap_reader.hpp"
#include "teleop/transport/detail/backend.hpp"
#include "teleop/transport/qos.hpp"
#include "teleop/transport/raw_capture.hpp"

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace teleop::replay {

struct ReplayOptions {
  std::string file;
  transport::Vendor vendor{transport::Vendor::fastdds};
  int domain{0};
  double rate{1.0};
  int loops{1};                     // passes over the window; 0: until stopped
  std::vector<std::string> topics;  // DDS topics (or MCAP channel topics) to publish; empty: all
  std::string side;                 // "leader" | "follower": that side's topics; "" any
  std::optional<int> from_domain;   // the recording's source domain, when it holds several
  double start_s{0.0};              // window, seconds after the recording's first message
  double end_s{0.0};                // 0: to the end
  bool paused{false};               // start paused: commands on stdin (docs/record.md "Replay")
  bool restamp{true};               // map the samples' stamps onto the replay's wall clock
  double wait_match_s{5.0};         // wait for a reader of every topic before starting
  bool quiet{false};
  transport::QosProfile qos;
};

// One recorded channel the replay publishes.
struct PlannedChannel {
  std::uint16_t channel_id{0};
  std::string mcap_topic;
  std::string dds_topic;
  transport::WireType type{};
  std::string qos_class;
  int source_domain{-1};
  std::uint64_t recorded{0};  // messages in the recording (from its statistics; 0 unknown)
};

struct Plan {
  std::vector<PlannedChannel> channels;
  std::uint64_t window_start_ns{0};
  std::uint64_t window_end_ns{0};  // exclusive
};

// Chooses the channels and the window from an open recording. Returns an error text ("" when
// the plan is usable): unknown topic, a topic recorded from several domains without
// --from-domain, an empty window, a channel whose type is not a teleop type.
[[nodiscard]] std::string make_plan(const record::McapReader& reader, const ReplayOptions& o, Plan& out);

// Stdin commands while replaying; set by the control thread, read by the player.
struct Controls {
  std::atomic<bool> paused{false};
  std::atomic<int> steps{0};  // messages to publish while paused
  std::atomic<bool> quit{false};
};

// Publishes the plan; returns the summary JSON line. `exit_code`: 0 done, 1 read error in the
// recording (named in the line), 6 DDS failure (thrown as TransportError before anything is sent).
[[nodiscard]] std::string run_replay(const record::McapReader& reader, const Plan& plan, const ReplayOptions& o,
                                     Controls& controls, int& exit_code);

}  // namespace teleop::replay
