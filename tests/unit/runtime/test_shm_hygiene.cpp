#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "teleop/runtime/shm_hygiene.hpp"

namespace fs = std::filesystem;

TEST(ShmHygiene, RemovesUnusedFastDdsSegmentsAndKeepsOpenOnesAndOthers) {
  const fs::path dir = fs::temp_directory_path() / ("teleop-shm-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "fast_datasharing_01.0f.aa.bb") << "stale";
  std::ofstream(dir / "fastrtps_0123456789abcdef") << "stale";
  std::ofstream(dir / "fast_datasharing_02.0f.cc.dd") << "in use";
  std::ofstream(dir / "unrelated_segment") << "keep";
  const int fd = ::open((dir / "fast_datasharing_02.0f.cc.dd").c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);

  const auto r = teleop::runtime::remove_stale_fastdds_shm(dir.string());
  ::close(fd);

  EXPECT_EQ(r.removed.size(), 2u);
  EXPECT_FALSE(fs::exists(dir / "fast_datasharing_01.0f.aa.bb"));
  EXPECT_FALSE(fs::exists(dir / "fastrtps_0123456789abcdef"));
  EXPECT_TRUE(fs::exists(dir / "fast_datasharing_02.0f.cc.dd"));
  EXPECT_TRUE(fs::exists(dir / "unrelated_segment"));
  ASSERT_EQ(r.in_use.size(), 1u);
  EXPECT_EQ(r.in_use[0], "fast_datasharing_02.0f.cc.dd");
  fs::remove_all(dir);
}
