// The summary stage: teleop_sim's fields from the assembled rows plus the node's own (loop,
// rejects with their denominators, delays, modes, rows, clock, rig), written with the log's
// remaining files; the exit code of the run.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include "teleop/node/recorder.hpp"
#include "teleop/node/stages.hpp"
#include "teleop/node/tick_loop.hpp"
#include "teleop/runtime/realtime.hpp"

namespace teleop::node {

struct RunParts {
  const NodeOptions& o;
  const NodeConfig& cfg;
  const DdsPeerLink& link;
  const SessionClock& clock;
  const ClockSyncOutcome& clock_sync;
  const runtime::RealtimeReport& realtime;
  const TickLoop& loop;
  Recorder& rec;  // stopped: every row summarised
};

// The whole summary.json document.
[[nodiscard]] nlohmann::json node_summary(const RunParts& p);
// summary.json, divergence.csv (own history after a divergence), log.csv closed, plots; the
// closing line on stdout. Returns how the node ends: diverged (7), output failed (8), or ok.
[[nodiscard]] StageExit write_outputs(const RunParts& p, const Console& c);

}  // namespace teleop::node
