// log.csv's writer reports what it could not write instead of losing it silently: a full disk
// (/dev/full answers every write with ENOSPC) gives an error naming the file and the reason,
// and flush() hands rows to the kernel so a killed process keeps them.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>

#include "teleop/sim/log_writer.hpp"

namespace {

using teleop::sim::CsvLog;
using teleop::sim::TickRecord;

TickRecord row(double t) {
  TickRecord r;
  r.t_s = t;
  return r;
}

TEST(CsvLog, AFullDiskIsReportedWithTheFileAndTheReason) {
  CsvLog log("/dev/full", 2, 3, 2);
  for (int k = 0; k < 10; ++k) log.write(row(k * 1e-3));
  EXPECT_FALSE(log.flush());
  const std::string e = log.close();
  EXPECT_NE(e.find("/dev/full: No space left on device"), std::string::npos) << e;
  EXPECT_EQ(log.close(), e) << "idempotent";
}

TEST(CsvLog, FlushHandsTheRowsToTheKernelBeforeClose) {
  const std::string path = std::filesystem::temp_directory_path() / ("csvlog_" + std::to_string(::getpid()) + ".csv");
  CsvLog log(path, 2, 3, 2);
  for (int k = 0; k < 5; ++k) log.write(row(k * 1e-3));
  ASSERT_TRUE(log.flush());
  std::ifstream in(path);  // read while the writer is still open: what a SIGKILL would leave
  int lines = 0;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, 6) << "header and 5 rows";
  EXPECT_EQ(log.close(), "");
  std::filesystem::remove(path);
}

}  // namespace
