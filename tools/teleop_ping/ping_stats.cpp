#include "ping_stats.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::tools {

RttSummary summarize(const std::vector<std::int64_t>& rtt_ns, std::int64_t timeout_ns) {
  RttSummary s;
  s.samples = rtt_ns.size();
  std::vector<std::int64_t> ok;
  ok.reserve(rtt_ns.size());
  for (auto v : rtt_ns) {
    if (v >= 0 && v <= timeout_ns) ok.push_back(v);
  }
  s.lost = s.samples - ok.size();
  if (ok.empty()) return s;
  std::sort(ok.begin(), ok.end());
  auto pct = [&](double p) {
    const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(ok.size())));
    return static_cast<double>(ok[std::clamp<std::size_t>(rank, 1, ok.size()) - 1]) / 1000.0;
  };
  s.p50_us = pct(50);
  s.p90_us = pct(90);
  s.p99_us = pct(99);
  s.max_us = static_cast<double>(ok.back()) / 1000.0;
  return s;
}

}  // namespace teleop::tools
