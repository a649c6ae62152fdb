// Round-trip statistics of one teleop_ping run (percentiles over the received samples).
#pragma once

#include <cstdint>
#include <vector>

namespace teleop::tools {

struct RttSummary {
  std::size_t samples{0};
  std::size_t lost{0};
  double p50_us{0}, p90_us{0}, p99_us{0}, max_us{0};
};

// rtt_ns[i] < 0 or > timeout_ns counts as lost. Nearest-rank percentiles.
[[nodiscard]] RttSummary summarize(const std::vector<std::int64_t>& rtt_ns, std::int64_t timeout_ns);

}  // namespace teleop::tools
