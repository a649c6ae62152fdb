// log.csv: one row per logged tick, with a header naming every column
// (t, q/qdot/X/Xdot/e/tau/F of leader and follower, sync error, clearance, penetration).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "teleop/sim/records.hpp"

namespace teleop::sim {

class CsvLog {
 public:
  // Throws std::runtime_error if the file cannot be opened.
  CsvLog(const std::string& path, int leader_dof, int follower_dof, int task_dim, bool monitor_columns = false);
  ~CsvLog();
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;

  void write(const TickRecord& r);
  // Hands the buffered rows to the kernel, so a killed process keeps them (the nodes call it
  // about once a second). False once any write failed (disk full, I/O error).
  bool flush();
  // Flushes and closes; "" on success, else why (e.g. "No space left on device"). Idempotent.
  [[nodiscard]] std::string close();
  // 1-based column index of a header name (for plot scripts); 0 if absent.
  [[nodiscard]] int column(const std::string& name) const;
  [[nodiscard]] const std::vector<std::string>& header() const { return header_; }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  int error_ = 0;  // first errno of a failed write or flush
  int nl_, nf_, nx_;
  bool mon_ = false;
  std::vector<std::string> header_;
  std::vector<char> buf_;
};

}  // namespace teleop::sim
