// libFuzzer target: a scenario file (sim/scenarios/*.yaml) through load_scenario, the loader of
// teleop_sim, teleop_leader and teleop_follower, with its monitor:, link: and playout:
// sections (core/monitor, core/delay), then the robots it names through make_model, as the
// runner and the nodes build them. Contract: a Scenario, or ScenarioError naming the file; a
// scenario that loads has finite numbers where the runner divides and integrates by them.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "teleop/sim/model_factory.hpp"
#include "teleop/sim/scenario.hpp"

namespace sim = teleop::sim;
using teleop::fuzz::finding;

TELEOP_FUZZ_YAML_MUTATOR()

namespace {

void require_finite(double v, const char* what) {
  if (!std::isfinite(v)) finding(std::string("loaded scenario has a non-finite ") + what);
}

void check_side(const sim::SideSpec& s, const char* side) {
  for (double v : s.q0) require_finite(v, side);
  for (double v : s.qdot0) require_finite(v, side);
  for (Eigen::Index i = 0; i < s.law.K.size(); ++i) require_finite(s.law.K[i], side);
  for (Eigen::Index i = 0; i < s.law.theta0.size(); ++i) require_finite(s.law.theta0[i], side);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The monitoring scenarios name traces/step_*.txt next to themselves.
  static const bool traces =
      (teleop::fuzz::mirror_heads(TELEOP_FUZZ_SOURCE_DIR "/sim/scenarios/monitoring/traces", "traces"), true);
  (void)traces;
  const std::string path = teleop::fuzz::write_file("scenario.yaml", data, size);
  sim::Scenario sc;
  const bool ok = teleop::fuzz::expect_error<sim::ScenarioError>(path, [&] { sc = sim::load_scenario(path); });
  if (!ok) return 0;
  require_finite(sc.duration_s, "duration_s");
  require_finite(sc.control_rate_hz, "control_rate_hz");
  require_finite(sc.plant_rate_hz, "plant_rate_hz");
  require_finite(sc.gains.lambda, "gains.lambda");
  require_finite(sc.gains.k_r, "gains.k_r");
  require_finite(sc.gains.k_J, "gains.k_J");
  require_finite(sc.delay_leader_to_follower_s, "delay.leader_to_follower_s");
  require_finite(sc.delay_follower_to_leader_s, "delay.follower_to_leader_s");
  require_finite(sc.output.log_rate_hz, "output.log_rate_hz");
  if (sc.leader) check_side(*sc.leader, "leader value");
  check_side(sc.follower, "follower value");
  // The robots, as runner.cpp names them (sc.file + ": " + side + ".model").
  (void)teleop::fuzz::expect_error<sim::ScenarioError>(path, [&] {
    if (sc.leader) (void)sim::make_model(sc.leader->model, sc.file + ": leader.model");
    (void)sim::make_model(sc.follower.model, sc.file + ": follower.model");
    if (sc.follower.plant_model) (void)sim::make_model(*sc.follower.plant_model, sc.file + ": follower.plant_model");
  });
  return 0;
}
