#include "teleop/sim/log_writer.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace teleop::sim {

namespace {
const char* kAxis[] = {"x", "y", "z"};
}

CsvLog::CsvLog(const std::string& path, int leader_dof, int follower_dof, int task_dim, bool monitor_columns)
    : nl_(leader_dof), nf_(follower_dof), nx_(task_dim), mon_(monitor_columns) {
  path_ = path;
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(path + ": cannot open for writing");
  buf_.resize(1 << 20);
  std::setvbuf(f_, buf_.data(), _IOFBF, buf_.size());
  header_.push_back("t");
  auto side = [&](const std::string& p, int n) {
    for (const char* v : {"q", "qdot"})
      for (int i = 0; i < n; ++i) header_.push_back(p + "_" + v + std::to_string(i + 1));
    for (const char* v : {"X", "Xdot", "e"})
      for (int i = 0; i < nx_; ++i) header_.push_back(p + "_" + v + "_" + kAxis[i]);
    for (int i = 0; i < n; ++i) header_.push_back(p + "_tau" + std::to_string(i + 1));
  };
  side("r", nl_);
  side("s", nf_);
  for (int i = 0; i < nx_; ++i) header_.push_back(std::string("Fh_") + kAxis[i]);
  for (int i = 0; i < nx_; ++i) header_.push_back(std::string("Fe_") + kAxis[i]);
  for (int i = 0; i < nx_; ++i) header_.push_back(std::string("ref_") + kAxis[i]);
  for (const char* c : {"sync_error", "min_clearance", "penetration", "robust_inside_r", "robust_inside_s"})
    header_.push_back(c);
  if (mon_)  // docs/monitoring_in_sim.md
    for (const char* c : {"V_1", "V_1_bound", "V_2", "V_2_bound", "z_norm", "bound_radius", "lambda", "mode_r",
                          "mode_s", "passivity_W_s"})
      header_.push_back(c);
  for (std::size_t i = 0; i < header_.size(); ++i) std::fprintf(f_, i ? ",%s" : "%s", header_[i].c_str());
  std::fputc('\n', f_);
}

CsvLog::~CsvLog() { (void)close(); }

bool CsvLog::flush() {
  if (!f_) return error_ == 0;
  if ((std::fflush(f_) != 0 || std::ferror(f_)) && error_ == 0) error_ = errno ? errno : EIO;
  return error_ == 0;
}

std::string CsvLog::close() {
  if (f_) {
    (void)flush();
    if (std::fclose(f_) != 0 && error_ == 0) error_ = errno ? errno : EIO;
    f_ = nullptr;
  }
  return error_ == 0 ? std::string() : path_ + ": " + std::strerror(error_);
}

int CsvLog::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return static_cast<int>(i) + 1;
  return 0;
}

void CsvLog::write(const TickRecord& r) {
  std::fprintf(f_, "%.6g", r.t_s);
  auto vec = [&](const model::VecQ& v, int n, bool present) {
    for (int i = 0; i < n; ++i) std::fprintf(f_, ",%.7g", present && i < v.size() ? v[i] : 0.0);
  };
  auto vx = [&](const model::VecX& v) {
    for (int i = 0; i < nx_; ++i) std::fprintf(f_, ",%.7g", i < v.size() ? v[i] : 0.0);
  };
  auto side = [&](const SideRecord& s, int n) {
    vec(s.q, n, s.present);
    vec(s.qdot, n, s.present);
    vx(s.X);
    vx(s.Xdot);
    vx(s.e);
    vec(s.tau, n, s.present);
  };
  side(r.leader, nl_);
  side(r.follower, nf_);
  vx(r.leader.force);
  vx(r.follower.force);
  vx(r.reference);
  std::fprintf(f_, ",%.7g,%.7g,%.7g,%d,%d", r.sync_error_m, std::isfinite(r.min_clearance_m) ? r.min_clearance_m : -1.0,
               r.penetration_m, r.leader.robust_inside ? 1 : 0, r.follower.robust_inside ? 1 : 0);
  if (mon_) {
    const MonitorRecord& m = r.monitor;
    std::fprintf(f_, ",%.9g,%.9g,%.9g,%.9g,%.7g,%.7g,%.7g,%d,%d,%.7g", m.v1, m.v1_bound, m.v2, m.v2_bound, m.z_norm,
                 std::isfinite(m.radius) ? m.radius : -1.0, m.lambda, m.mode_r, m.mode_s, m.passivity_w_s);
  }
  std::fputc('\n', f_);
}

}  // namespace teleop::sim
