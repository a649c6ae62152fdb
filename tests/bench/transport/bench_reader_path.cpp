// bench_reader_path: CPU cost of the transport's own work per received sample, without any
// network: validation + per-writer seq check + ring push (vendor thread) and ring pop (loop).
// This is what the transport adds on top of the vendor on the receive side; the round-trip
// ratio (ping_overhead.sh) is this plus noise. Prints figures and one JSON line.
#include "teleop/transport/participant.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>

namespace tp = teleop::transport;

int main(int argc, char** argv) {
  CLI::App app{"CPU cost per sample of the transport's receive path (validation, seq check, ring)."};
  long iterations = 2'000'000;
  app.add_option("--iterations", iterations, "samples to push through")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  tp::ReaderOptions ro;
  ro.rules.expected_role = tp::Role::leader;
  ro.rules.expected_dim = 3;
  ro.rules.max_abs = 1e3;
  tp::detail::ReaderCore<tp::TaskSpaceState, tp::kReaderDepth> core(ro, {});
  tp::TaskSpaceState s;
  s.role = tp::Role::leader;
  s.dim = 3;
  s.x = {0.1, 0.2, 0.3};
  s.storage_count = 4;
  tp::Sample<tp::TaskSpaceState> out;
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 1; i <= iterations; ++i) {
    s.seq = static_cast<std::uint64_t>(i);
    core.on_sample(&s, 42);
    if (!core.ring_.try_pop(out)) return 1;
  }
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                    static_cast<double>(iterations);
  std::printf("transport receive path: %.1f ns per TaskSpaceState (validate + seq + push + pop), %ld samples\n", ns,
              iterations);
  std::printf("{\"bench\":\"transport_reader_path\",\"ns_per_sample\":%.1f,\"iterations\":%ld,\"accepted\":%llu}\n", ns,
              iterations, static_cast<unsigned long long>(core.rejects_.accepted.load()));
  return 0;
}
