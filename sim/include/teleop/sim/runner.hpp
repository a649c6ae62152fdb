// The single-process scenario runner: leader and follower sides (core/control), truth
// plants, actuators, operator, environment and one delay line per direction, stepped
// on a fixed control tick with the plants sub-stepped at the plant rate.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "teleop/sim/records.hpp"
#include "teleop/sim/scenario.hpp"
#include "teleop/sim/summary.hpp"

namespace teleop::sim {

struct RunOptions {
  std::string out_dir;  // empty: no files (tests)
  bool write_log = true;
  bool plots = true;
  // Called about every 0.5 % of the run with the fraction done.
  std::function<void(double)> progress;
  // Called after every control tick with its record (tests, custom metrics).
  std::function<void(const TickRecord&)> on_tick;
  // Called after on_tick: true ends the run there (not a divergence; evaluation batches).
  std::function<bool(const TickRecord&)> stop_when;
};

struct RunResult {
  nlohmann::json summary;
  std::vector<PhaseStats> phases;
  bool diverged = false;
  std::string divergence_reason;
  double wall_s = 0.0;
  double sim_time_s = 0.0;
  std::size_t steps = 0;
  double control_step_mean_us = 0.0;  // time in the two laws per tick
};

// Throws ScenarioError (bad models/parameters) before the first tick.
RunResult run_scenario(const Scenario& sc, const RunOptions& opt);

}  // namespace teleop::sim
