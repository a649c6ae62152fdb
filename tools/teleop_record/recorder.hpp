// The recording side of teleop_record: capture readers on every teleop topic of each source
// (vendor, domain) push the received bytes into a bounded lock-free queue from the vendor's
// listener threads; one writer thread drains it into McapWriter, flushes chunks on a timer
// (bounding what a SIGKILL loses) and rotates files. Drops are counted per channel, never silent.
#pragma once

#include "teleop/record/mcap_types.hpp"
#include "teleop/transport/detail/backend.hpp"
#include "teleop/transport/qos.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>
#include "sources.hpp"  // Source

namespace teleop::record_tool {

struct RecorderOptions {
  std::vector<Source> sources;
  std::string out{"session.mcap"};
  record::Compression compression{record::Compression::kZstd};
  std::uint64_t chunk_bytes{1u << 20};
  double flush_s{1.0};            // close the open chunk at least this often (0: only by size)
  std::uint64_t rotate_bytes{0};  // 0: no rotation by size
  double rotate_s{0.0};           // 0: no rotation by time
  double duration_s{0.0};         // 0: until SIGINT/SIGTERM
  transport::QosProfile qos;
  std::vector<std::string> topics;  // DDS topic names to record; empty: every teleop topic
};

// Receive-queue capacity and the largest sample it holds (every wire type is bounded below it).
inline constexpr std::size_t kQueueCapacity = 8192;
inline constexpr std::size_t kMaxSampleBytes = 512;

// The MCAP file of part `index` (1, 2, ...) when rotating: "a/b.mcap" -> "a/b-0001.mcap".
[[nodiscard]] std::string part_path(const std::string& out, int index);

// Records until the duration ends, a shutdown signal arrives or writing fails. Prints progress
// (matches, first drops) on stderr and returns the summary JSON line. Throws on start-up failures
// (cannot open the file, DDS refuses); `exit_code` is 0, or 1 after a write error.
[[nodiscard]] std::string run_recorder(const RecorderOptions& o, int& exit_code);

}  // namespace teleop::record_tool
