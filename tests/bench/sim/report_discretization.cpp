// report_discretization: every scenario run three ways, at 1 kHz with the explicit law (the
// dissertation's continuous law sampled as written), at 1 kHz with the implicit law, and as
// its continuous-time reference (the law at the integrator's rate), plus the implicit run
// from N starts perturbed by 1e-9 rad (sensitivity). Prints the docs/control.md table
// ("Discrete time"), one JSON line per run and a final JSON line. Not a timing benchmark:
// the figures are properties of the runs, the same on any machine.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "teleop/sim/continuous_reference.hpp"
#include "teleop/sim/runner.hpp"
#include "teleop/sim/scenario.hpp"

using namespace teleop;
using nlohmann::json;

namespace {

struct Job {
  std::string scenario, variant;
  int start = 0;  // perturbed start index (0 = the file's q0)
  sim::Scenario sc;
  json result;
};

void set_discretization(sim::Scenario& sc, control::Discretization d) {
  sc.discretization = d;
  sc.follower.law.discretization = d;
  if (sc.leader) sc.leader->law.discretization = d;
}

void perturb(sim::Scenario& sc, int start, double size) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(1000 + start));
  std::uniform_real_distribution<double> u(-size, size);
  for (double& q : sc.follower.q0) q += u(rng);
  if (sc.leader)
    for (double& q : sc.leader->q0) q += u(rng);
}

json metrics(const sim::RunResult& r) {
  const json& s = r.summary;
  double worst_final = 0.0;
  std::vector<double> finals;
  for (const auto& p : s["phases"]) {
    finals.push_back(p["final_sync_error_m"].get<double>());
    worst_final = std::max(worst_final, finals.back());
  }
  const json& f = s["follower"];
  json j{{"diverged", r.diverged},
         {"sim_time_s", r.sim_time_s},
         {"sync_rms_m", s["sync_error_m"]["rms"]},
         {"phase_finals_m", finals},
         {"worst_phase_final_m", worst_final},
         {"follower_tau_max_after_settle", f["max_abs_torque_after_settle"]},
         {"follower_tau_max", f["max_abs_torque"]},
         {"follower_torque_variation_Nm_per_s", f["torque_variation_Nm_per_s"]},
         {"follower_tip_speed_max_m_s", f["tip_speed_m_s"]["max"]},
         {"follower_saturated_fraction", f["saturated_fraction"]}};
  if (!s["leader"].is_null()) {
    j["leader_tau_max_after_settle"] = s["leader"]["max_abs_torque_after_settle"];
    j["leader_torque_variation_Nm_per_s"] = s["leader"]["torque_variation_Nm_per_s"];
  }
  if (r.diverged) j["divergence"] = r.divergence_reason;
  return j;
}

std::string fmt(const json& v, const char* f, double scale = 1.0) {
  if (v.is_null()) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v.get<double>() * scale);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Explicit vs implicit vs continuous-time reference for every scenario, plus a sensitivity check."};
  std::vector<std::string> names;
  int starts = 8, jobs = 2;
  double duration = 0.0, rate = sim::kContinuousReferenceRateHz, perturbation = 1e-9;
  bool no_continuous = false;
  app.add_option("--scenario", names, "scenario names in sim/scenarios (default: every file there)");
  app.add_option("--starts", starts, "perturbed starts of the implicit run (sensitivity), 0 = none")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--perturbation", perturbation, "size of the start perturbation [rad], uniform +-")
      ->capture_default_str();
  app.add_option("--duration", duration, "override every scenario's duration [s] (0 = the file's)");
  app.add_option("--continuous-rate", rate, "rate of the continuous-time reference [Hz]")->capture_default_str();
  app.add_flag("--no-continuous", no_continuous, "skip the continuous-time reference (it is the slow part)");
  app.add_option("-j,--jobs", jobs, "runs in parallel")->check(CLI::PositiveNumber);
  app.footer("Example: report_discretization --scenario spatial_rtsbt --starts 8 -j 2");
  CLI11_PARSE(app, argc, argv);
  if (names.empty()) {
    for (const auto& e : std::filesystem::directory_iterator(TELEOP_SCENARIO_DIR))
      if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
    std::sort(names.begin(), names.end());
  }

  std::vector<Job> work;
  for (const auto& name : names) {
    sim::Scenario base = sim::load_scenario(std::string(TELEOP_SCENARIO_DIR) + "/" + name + ".yaml");
    if (duration > 0) base.duration_s = duration;
    sim::Scenario ex = base, im = base;
    set_discretization(ex, control::Discretization::kExplicit);
    set_discretization(im, control::Discretization::kImplicit);
    work.push_back({name, "explicit", 0, ex, {}});
    work.push_back({name, "implicit", 0, im, {}});
    if (!no_continuous) work.push_back({name, "continuous", 0, sim::continuous_reference(im, rate), {}});
    for (int k = 1; k <= starts; ++k) {
      sim::Scenario p = im;
      perturb(p, k, perturbation);
      work.push_back({name, "implicit_perturbed", k, p, {}});
    }
  }
  // Longest first, so the two cores finish together.
  std::vector<std::size_t> order(work.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return work[a].sc.duration_s * work[a].sc.control_rate_hz > work[b].sc.duration_s * work[b].sc.control_rate_hz;
  });
  std::atomic<std::size_t> next{0};
  std::mutex io;
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < order.size();) {
      Job& j = work[order[i]];
      try {
        const auto r = sim::run_scenario(j.sc, sim::RunOptions{});
        j.result = metrics(r);
      } catch (const std::exception& e) {
        j.result = {{"error", e.what()}};
      }
      std::lock_guard<std::mutex> lk(io);
      json line{{"scenario", j.scenario}, {"variant", j.variant}, {"start", j.start}, {"result", j.result}};
      std::printf("%s\n", line.dump().c_str());
      std::fflush(stdout);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < jobs; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  json all = json::object();
  std::printf(
      "\n| scenario | variant | sync rms [m] | worst phase final [mm] | follower peak tau after 0.5 s | torque "
      "variation [Nm/s] | tip speed max [m/s] | at limit | outcome |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& name : names) {
    std::vector<double> rms;
    bool perturbed_diverged = false;
    for (const auto& j : work) {
      if (j.scenario != name) continue;
      all[name][j.variant + (j.start ? "_" + std::to_string(j.start) : "")] = j.result;
      if (j.variant == "implicit_perturbed" || (j.variant == "implicit")) {
        if (j.result.contains("sync_rms_m")) rms.push_back(j.result["sync_rms_m"].get<double>());
        perturbed_diverged = perturbed_diverged || j.result.value("diverged", true);
      }
      if (j.variant == "implicit_perturbed") continue;
      const json& r = j.result;
      if (r.contains("error")) {
        std::printf("| %s | %s | error: %s |||||||\n", name.c_str(), j.variant.c_str(),
                    r["error"].get<std::string>().c_str());
        continue;
      }
      std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", name.c_str(), j.variant.c_str(),
                  fmt(r["sync_rms_m"], "%.4f").c_str(), fmt(r["worst_phase_final_m"], "%.1f", 1e3).c_str(),
                  fmt(r["follower_tau_max_after_settle"], "%.2f").c_str(),
                  fmt(r["follower_torque_variation_Nm_per_s"], "%.1f").c_str(),
                  fmt(r["follower_tip_speed_max_m_s"], "%.2f").c_str(),
                  fmt(r["follower_saturated_fraction"], "%.2f%%", 100.0).c_str(),
                  r["diverged"].get<bool>() ? r.value("divergence", std::string("diverged")).c_str() : "bounded");
    }
    if (rms.size() > 1) {
      const auto [lo, hi] = std::minmax_element(rms.begin(), rms.end());
      const double spread = *hi / *lo - 1.0;
      all[name]["sensitivity"] = {{"starts", rms.size()}, {"perturbation_rad", perturbation},
                                  {"sync_rms_min", *lo},  {"sync_rms_max", *hi},
                                  {"spread", spread},     {"any_diverged", perturbed_diverged}};
      std::printf("| %s | implicit, %zu starts +-%.0e rad | %.4f-%.4f (spread %.2f%%) |||||| %s |\n", name.c_str(),
                  rms.size(), perturbation, *lo, *hi, 100.0 * spread,
                  perturbed_diverged ? "some diverged" : "all bounded");
    }
  }
  std::printf("\n%s\n", json{{"report", "discretization"}, {"continuous_rate_hz", rate}, {"runs", all}}.dump().c_str());
  return 0;
}
