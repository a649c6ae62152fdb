// libFuzzer target: the link (delay) profiles. One input goes through the three loaders that
// read this format:
//   - delay_emulator::load_profile (deploy/profiles/*.yaml: per topic class a QoS section and
//     both directions' link profiles), ProfileError naming the file;
//   - delay::load_link_profiles(file, "link") (a scenario's link: section), runtime_error;
//   - delay::parse_playout_config(root["playout"]) (a scenario's playout: section), runtime_error;
// and what loads is then used as the relay and the nodes use it: a LinkModel per direction
// draws a few samples, a PlayoutBuffer is built. A relative trace path resolves next to the
// profile (the scratch directory holds a small valid trace, trace.txt).
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "teleop/delay/link_model.hpp"
#include "teleop/delay/playout_buffer.hpp"
#include "teleop/delay/profile_yaml.hpp"
#include "teleop/delay_emulator/profile.hpp"

namespace dl = teleop::delay;
using teleop::fuzz::finding;

TELEOP_FUZZ_YAML_MUTATOR()

namespace {

void check_profile(const dl::LinkProfile& p, const std::string& where) {
  auto finite_nonneg = [&](double v, const char* f) {
    if (!(std::isfinite(v) && v >= 0.0)) finding(where + "." + f + ": accepted " + std::to_string(v));
  };
  auto probability = [&](double v, const char* f) {
    if (!(v >= 0.0 && v <= 1.0)) finding(where + "." + f + ": accepted probability " + std::to_string(v));
  };
  finite_nonneg(p.delay_s, "delay_s");
  finite_nonneg(p.jitter.sigma_s, "jitter.sigma_s");
  finite_nonneg(p.jitter.scale_s, "jitter.scale_s");
  finite_nonneg(p.jitter.clip_s, "jitter.clip_s");
  finite_nonneg(p.duplicate_gap_s, "duplicate.gap_s");
  finite_nonneg(p.bandwidth.rate_bytes_per_s, "bandwidth.rate_bytes_per_s");
  finite_nonneg(p.bandwidth.bucket_bytes, "bandwidth.bucket_bytes");
  finite_nonneg(p.bandwidth.queue_limit_s, "bandwidth.queue_limit_s");
  probability(p.duplicate_p, "duplicate.p");
  probability(p.loss.p, "loss.p");
  probability(p.loss.p_good_bad, "loss.p_good_bad");
  probability(p.loss.p_bad_good, "loss.p_bad_good");
  probability(p.loss.loss_good, "loss.loss_good");
  probability(p.loss.loss_bad, "loss.loss_bad");
  // The relay: samples sent every ms, as a 1 kHz state stream.
  dl::LinkModel m(p);
  for (int i = 0; i < 8; ++i) (void)m.on_send(1'000'000'000LL + i * 1'000'000LL, 200);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The monitoring scenarios name traces/step_*.txt next to themselves.
  static const bool traces =
      (teleop::fuzz::mirror_heads(TELEOP_FUZZ_SOURCE_DIR "/sim/scenarios/monitoring/traces", "traces"), true);
  (void)traces;
  static const std::string trace = teleop::fuzz::write_file("trace.txt", "20\n25ms\nlost\n800us\n");
  (void)trace;
  const std::string path = teleop::fuzz::write_file("profile.yaml", data, size);

  teleop::delay_emulator::EmulatorProfile ep;
  if (teleop::fuzz::expect_error<teleop::delay_emulator::ProfileError>(path, [&] {
        ep = teleop::delay_emulator::load_profile(path,
                                                  size % 3 == 0 ? std::optional<std::uint64_t>(size) : std::nullopt);
      })) {
    for (const auto& [cls, link] : ep.topics) {
      check_profile(link.links.leader_to_follower, "topics." + cls + ".leader_to_follower");
      check_profile(link.links.follower_to_leader, "topics." + cls + ".follower_to_leader");
    }
  }

  dl::LinkProfiles lp;
  if (teleop::fuzz::expect_error<std::runtime_error>(path, [&] { lp = dl::load_link_profiles(path, "link"); })) {
    check_profile(lp.leader_to_follower, "link.leader_to_follower");
    check_profile(lp.follower_to_leader, "link.follower_to_leader");
  }

  YAML::Node root;
  try {
    root = YAML::Load(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const YAML::Exception&) {
    return 0;  // not YAML: the callers report that themselves (load_file)
  }
  if (!root.IsMap()) return 0;
  dl::PlayoutConfig pc;
  if (teleop::fuzz::expect_error<std::runtime_error>(
          path, [&] { pc = dl::parse_playout_config(root["playout"], path, "playout"); })) {
    dl::PlayoutBuffer<double> buf(pc);  // the node builds one from the section
    (void)buf.push(1'000'000, 1'000'000 + static_cast<std::int64_t>(size), 1.0);
  }
  return 0;
}
