// Recorder: rows assembled in the loop, summarised and logged by the writer thread.
#include "teleop/node/recorder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace teleop::node {

using model::VecQ;
using model::VecX;

Recorder::Recorder(const sim::Scenario& sc, const RecorderOptions& o)
    : leader_(o.leader),
      dt_(o.dt),
      duration_s_(sc.duration_s),
      nx_(o.nx),
      log_every_(static_cast<std::int64_t>(std::max(1.0, std::round(sc.control_rate_hz / sc.output.log_rate_hz)))),
      summary_(sc.name, sim::full_schedule(sc.op.schedule, sc.duration_s), !sc.obstacles.empty(), !sc.walls.empty()),
      history_(static_cast<std::size_t>(std::ceil(o.history_s / o.dt))) {
  if (!o.log_dir.empty()) {
    std::filesystem::create_directories(o.log_dir);
    csv_ = std::make_unique<sim::CsvLog>(o.log_dir + "/log.csv", leader_ ? o.ndof : o.peer_dof,
                                         leader_ ? o.peer_dof : o.ndof, o.nx, true);
    header_ = csv_->header();
  }
  for (auto& h : history_) {
    h.rec.q = h.rec.qdot = h.rec.tau = VecQ::Zero(o.ndof);
    h.rec.X = h.rec.Xdot = h.rec.e = h.rec.force = VecX::Zero(o.nx);
  }
  remote_.present = false;
  remote_.q = remote_.qdot = remote_.tau = VecQ::Zero(o.peer_dof);
  remote_.X = remote_.Xdot = remote_.e = remote_.force = VecX::Zero(o.nx);
  row_.reference = VecX::Zero(o.nx);
}

Recorder::~Recorder() { stop(); }

void Recorder::start() {
  writer_ = std::thread([this] { drain(); });
}

void Recorder::drain() {
  sim::TickRecord r;
  // log.csv goes to the kernel about once a second: a node killed mid-session keeps its rows.
  auto flush_at = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  for (;;) {
    if (csv_ && std::chrono::steady_clock::now() >= flush_at) {
      (void)csv_->flush();
      flush_at += std::chrono::seconds(1);
    }
    bool any = false;
    while (rows_.try_pop(r)) {
      any = true;
      summary_.add(r);
      const auto k = static_cast<std::int64_t>(std::llround(r.t_s / dt_));
      if (csv_ && k % log_every_ == 0) csv_->write(r);
      ++written_;
    }
    if (!any) {
      if (stop_.load(std::memory_order_acquire)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
}

void Recorder::stop() {
  stop_.store(true, std::memory_order_release);
  if (writer_.joinable()) writer_.join();
}

void Recorder::note_own(std::int64_t g, const RobotPort& robot, const control::LawOutput& lo, const VecQ& tau,
                        int mode) noexcept {
  HistoryEntry& h = history_[static_cast<std::size_t>(g) % history_.size()];
  h.grid = g;
  h.rec.present = true;
  h.rec.q = robot.q();
  h.rec.qdot = robot.qdot();
  h.rec.tau = tau;
  h.rec.X = robot.true_X();  // as teleop_sim records it: the truth, not what a faulty sensor reports
  h.rec.Xdot = robot.true_Xdot();
  h.rec.e = lo.e;
  h.rec.force = robot.force();
  h.rec.robust_inside = lo.robust_layer.inside;
  h.rec.disturbance_inside = lo.disturbance_layer.inside;
  h.rec.saturated = lo.limits.saturated;
  h.rec.implicit_fallback = lo.implicit_fallback;
  h.penetration_m = robot.penetration_m();
  h.mode = mode;
}

void Recorder::on_peer(std::int64_t g, const transport::TaskSpaceState& m, const sim::MonitorRecord& mon) noexcept {
  if (g < 0 || static_cast<double>(g) * dt_ >= duration_s_ - 0.5 * dt_) return;
  if (history_[static_cast<std::size_t>(g) % history_.size()].grid == g)
    assemble(g, m, mon);
  else
    ++unassembled_;
}

void Recorder::assemble(std::int64_t g, const transport::TaskSpaceState& m, const sim::MonitorRecord& mon) noexcept {
  const HistoryEntry& h = history_[static_cast<std::size_t>(g) % history_.size()];
  for (int i = 0; i < nx_; ++i) {
    remote_.X[i] = m.x[static_cast<std::size_t>(i)];
    remote_.Xdot[i] = m.xdot[static_cast<std::size_t>(i)];
    remote_.force[i] = m.force[static_cast<std::size_t>(i)];
  }
  row_.t_s = static_cast<double>(g) * dt_;
  row_.leader = leader_ ? h.rec : remote_;
  row_.follower = leader_ ? remote_ : h.rec;
  row_.reference = row_.leader.X;
  row_.sync_error_m = (row_.follower.X - row_.leader.X).norm();
  row_.penetration_m = leader_ ? 0.0 : h.penetration_m;
  row_.monitor = mon;
  (leader_ ? row_.monitor.mode_r : row_.monitor.mode_s) = h.mode;
  if (!rows_.try_push(row_)) ++dropped_;
}

nlohmann::json Recorder::finish(double sim_time_s, double wall_s, bool diverged, const std::string& reason) {
  return summary_.finish(sim_time_s, wall_s, diverged, reason);
}

std::string Recorder::close_log() {
  std::string e = csv_ ? csv_->close() : std::string();  // flushed before gnuplot reads it
  csv_.reset();
  return e;
}

RowCounts Recorder::counts() const noexcept { return RowCounts{written_, unassembled_, dropped_}; }

void Recorder::write_own_history(const std::string& path) const {
  std::vector<const HistoryEntry*> rows;
  for (const auto& h : history_)
    if (h.grid != INT64_MIN) rows.push_back(&h);
  std::sort(rows.begin(), rows.end(), [](const HistoryEntry* a, const HistoryEntry* b) { return a->grid < b->grid; });
  std::ofstream f(path);
  if (rows.empty()) return;
  const auto& r0 = rows.front()->rec;
  f << "t";
  auto head = [&](const char* n, Eigen::Index k) {
    for (Eigen::Index i = 0; i < k; ++i) f << "," << n << i + 1;
  };
  head("q", r0.q.size()), head("qdot", r0.qdot.size()), head("tau", r0.tau.size()), head("X", r0.X.size());
  head("Xdot", r0.Xdot.size()), head("e", r0.e.size());
  f << "\n";
  f.precision(9);
  for (const HistoryEntry* h : rows) {
    f << static_cast<double>(h->grid) * dt_;
    for (const auto* v : {&h->rec.q, &h->rec.qdot, &h->rec.tau})
      for (Eigen::Index i = 0; i < v->size(); ++i) f << "," << (*v)[i];
    for (const auto* v : {&h->rec.X, &h->rec.Xdot, &h->rec.e})
      for (Eigen::Index i = 0; i < v->size(); ++i) f << "," << (*v)[i];
    f << "\n";
  }
}

}  // namespace teleop::node
