// libFuzzer target: a delay trace file (the link profile's trace:, e.g.
// sim/scenarios/monitoring/traces/*.txt) through delay::parse_trace, the parser load_trace
// runs. Contract: delays, or std::runtime_error naming the file and line; every delay that
// loads is finite and >= 0, or -1 for a lost sample.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "fuzz_support.hpp"
#include "teleop/delay/trace.hpp"

using teleop::fuzz::finding;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<double> d;
  if (!teleop::fuzz::expect_error<std::runtime_error>("trace.txt",
                                                      [&] { d = teleop::delay::parse_trace(in, "trace.txt"); }))
    return 0;
  if (d.empty()) finding("empty trace accepted");
  for (double v : d)
    if (!(v == -1.0 || (std::isfinite(v) && v >= 0.0))) finding("trace: delay " + std::to_string(v) + " accepted");
  return 0;
}
