// bench_control: realtime factor of spatial_rtsbt (80 s, target >= 40x) and
// planar_rtsbt_exp (80 s, target >= 200x) without file output, the mean time of the two
// control laws per tick, and the time of one follower law step in isolation.
// Usage: bench_control [repeats]   (best of `repeats` runs, default 3)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "teleop/control/task_space_law.hpp"
#include "teleop/model/presets.hpp"
#include "teleop/sim/runner.hpp"
#include "teleop/sim/scenario.hpp"

using namespace teleop;

namespace {
struct Figures {
  double rtf = 0, wall_s = 0, step_us = 0;
};

Figures bench_scenario(const std::string& name, int repeats) {
  const auto sc = sim::load_scenario(std::string(TELEOP_SCENARIO_DIR) + "/" + name + ".yaml");
  Figures best;
  for (int i = 0; i < repeats; ++i) {
    const auto r = sim::run_scenario(sc, sim::RunOptions{});
    const double rtf = r.sim_time_s / r.wall_s;
    if (rtf > best.rtf) best = Figures{rtf, r.wall_s, r.control_step_mean_us};
  }
  return best;
}

// One spatial follower law step (kinematics, J^+, sub-task, regressor, robust terms).
double follower_step_us() {
  const auto sc = sim::load_scenario(std::string(TELEOP_SCENARIO_DIR) + "/spatial_rtsbt_avoid.yaml");
  auto m = model::make_preset("spatial2_sim");
  control::TaskSpaceLaw law(*m, sc.follower.law, sc.follower.subtasks);
  model::VecQ q(4), qd(4);
  q << 0.5, -0.5, 0.3, 0.5;
  qd << 0.1, 0.2, -0.1, 0.05;
  control::RemoteState rs;
  rs.X = model::VecX::Constant(3, 0.3);
  rs.Xdot = model::VecX::Zero(3);
  const int n = 20000;
  double acc = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < n; ++k) {
    q[0] += 1e-6;
    acc += law.step(q, qd, rs, 1e-3).tau[0];
  }
  const double us = 1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n;
  if (!std::isfinite(acc)) std::printf("(non-finite torque)\n");
  return us;
}
}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const Figures sp = bench_scenario("spatial_rtsbt", repeats);
  const Figures pl = bench_scenario("planar_rtsbt_exp", repeats);
  const double fol = follower_step_us();
  std::printf("spatial_rtsbt     80 s: %.2f s wall, %.1fx real time (target 40x), laws %.2f us/tick\n", sp.wall_s,
              sp.rtf, sp.step_us);
  std::printf("planar_rtsbt_exp  80 s: %.2f s wall, %.1fx real time (target 200x), laws %.2f us/tick\n", pl.wall_s,
              pl.rtf, pl.step_us);
  std::printf("spatial follower law step with collision avoidance: %.2f us\n", fol);
  nlohmann::json j{{"bench", "control"},
                   {"spatial_rtsbt_realtime_factor", sp.rtf},
                   {"spatial_rtsbt_wall_s", sp.wall_s},
                   {"spatial_rtsbt_laws_us_per_tick", sp.step_us},
                   {"planar_rtsbt_exp_realtime_factor", pl.rtf},
                   {"planar_rtsbt_exp_wall_s", pl.wall_s},
                   {"planar_rtsbt_exp_laws_us_per_tick", pl.step_us},
                   {"spatial_follower_step_avoid_us", fol}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}
