#include "teleop/runtime/shm_hygiene.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <system_error>

namespace teleop::runtime {

namespace fs = std::filesystem;

namespace {
bool is_fastdds_segment(const std::string& name) {
  return name.rfind("fast_datasharing_", 0) == 0 || name.rfind("fastrtps_", 0) == 0;
}

// Every path under dir that some process has mapped (/proc/*/maps) or open (/proc/*/fd).
std::set<std::string> paths_in_use(const fs::path& dir) {
  std::set<std::string> used;
  std::error_code ec;
  const std::string prefix = dir.string() + "/";
  for (const auto& proc : fs::directory_iterator("/proc", ec)) {
    const std::string pid = proc.path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream maps(proc.path() / "maps");
    for (std::string line; std::getline(maps, line);) {
      const auto at = line.find(prefix);
      if (at != std::string::npos) used.insert(line.substr(at));
    }
    std::error_code fd_ec;
    for (const auto& fd : fs::directory_iterator(proc.path() / "fd", fd_ec)) {
      std::error_code link_ec;
      const auto target = fs::read_symlink(fd.path(), link_ec).string();
      if (!link_ec && target.rfind(prefix, 0) == 0) used.insert(target);
    }
  }
  return used;
}
}  // namespace

ShmCleanup remove_stale_fastdds_shm(const std::string& dir) {
  ShmCleanup out;
  std::error_code ec;
  std::vector<fs::path> candidates;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file(ec) && is_fastdds_segment(e.path().filename().string())) candidates.push_back(e.path());
  }
  if (candidates.empty()) return out;
  const auto used = paths_in_use(fs::path(dir));
  for (const auto& p : candidates) {
    const auto name = p.filename().string();
    if (used.count(p.string()) != 0 || used.count(p.string() + " (deleted)") != 0) {
      out.in_use.push_back(name);
      continue;
    }
    std::error_code rm_ec;
    if (fs::remove(p, rm_ec)) out.removed.push_back(name);
  }
  return out;
}

}  // namespace teleop::runtime
