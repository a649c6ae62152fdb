// The node's recorder: its own state per tick (a history as long as the delays), the peer's
// samples assembled with the own state of the same instant into rows (as teleop_sim's), and a
// writer thread that summarises rows and writes log.csv, so file I/O never stalls a tick.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "teleop/control/task_space_law.hpp"
#include "teleop/node/record_ring.hpp"
#include "teleop/node/robot_port.hpp"
#include "teleop/sim/log_writer.hpp"
#include "teleop/sim/records.hpp"
#include "teleop/sim/scenario.hpp"
#include "teleop/sim/summary.hpp"
#include "teleop/transport/messages.hpp"

namespace teleop::node {

struct HistoryEntry {
  std::int64_t grid = INT64_MIN;
  sim::SideRecord rec;
  double penetration_m = 0.0;
  int mode = 0;  // this node's supervisor mode at that tick (monitor::Mode)
};

struct RecorderOptions {
  std::string log_dir;  // empty: rows summarised, no log.csv
  bool leader = false;
  int ndof = 0, peer_dof = 0, nx = 0;
  double dt = 1e-3;
  double history_s = 1.0;  // own states kept this long (the longest delay + margin)
};

struct RowCounts {
  std::uint64_t written = 0;      // rows summarised (and logged at the log rate)
  std::uint64_t unassembled = 0;  // a peer sample whose instant is no longer (or not yet) in the history
  std::uint64_t dropped = 0;      // the writer's ring was full
};

class Recorder {
 public:
  // Throws std::exception when log.csv cannot be created (the caller names --log).
  Recorder(const sim::Scenario& sc, const RecorderOptions& o);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void start();  // the writer thread
  // Loop side (no allocation): this node's state at grid instant g after the law ran.
  void note_own(std::int64_t g, const RobotPort& robot, const control::LawOutput& lo, const model::VecQ& tau,
                int mode) noexcept;
  // Loop side: the peer's sample of grid instant g meets our state of that instant (note_own(g)
  // first: TickLoop holds a sample that came before our tick until then).
  void on_peer(std::int64_t g, const transport::TaskSpaceState& m, const sim::MonitorRecord& mon) noexcept;
  // Joins the writer: every pushed row is summarised after this.
  void stop();

  [[nodiscard]] nlohmann::json finish(double sim_time_s, double wall_s, bool diverged, const std::string& reason);
  [[nodiscard]] std::string close_log();  // "" or why log.csv could not be written
  [[nodiscard]] const std::vector<std::string>& header() const noexcept { return header_; }
  [[nodiscard]] RowCounts counts() const noexcept;
  // Flight recorder: log.csv rows need the peer's sample of the same instant, so the last Tbar
  // before a divergence is missing there; the own history has it at full rate.
  void write_own_history(const std::string& path) const;

 private:
  void assemble(std::int64_t g, const transport::TaskSpaceState& m, const sim::MonitorRecord& mon) noexcept;
  void drain();

  bool leader_;
  double dt_, duration_s_;
  int nx_;
  std::int64_t log_every_;
  std::unique_ptr<sim::CsvLog> csv_;
  std::vector<std::string> header_;
  sim::SummaryBuilder summary_;
  RecordRing<sim::TickRecord> rows_{4096};
  std::atomic<bool> stop_{false};
  std::thread writer_;
  std::uint64_t written_ = 0;  // the writer thread's; read after stop()

  std::vector<HistoryEntry> history_;
  sim::SideRecord remote_;
  sim::TickRecord row_;
  std::uint64_t unassembled_ = 0, dropped_ = 0;
};

}  // namespace teleop::node
