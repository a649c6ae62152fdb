// Median time of one full model evaluation (h, J, Jdot, M, C, G, K q, B, Y in one
// compute_regressor call) per preset, against the bar: spatial2_sim <= 20 us,
// planar3_sim <= 8 us. spatial2_sim_cv (bend-vector chart) is timed at the bend-vector images
// of states drawn like spatial2_sim's, and its time is reported against spatial2_sim's.
// Prints a table and one JSON line. Usage: bench_model [reps]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "teleop/model/pcc_chart.hpp"
#include "teleop/model/presets.hpp"

using namespace teleop::model;

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(10, std::atoi(argv[1])) : 5000;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::string json = "{\"bench\":\"model_full_evaluation\",\"unit\":\"us\",\"reps\":" + std::to_string(reps);
  std::printf("%-16s %5s %12s %12s %10s\n", "preset", "dof", "median_us", "p90_us", "bar_us");
  volatile double sink = 0.0;
  double med_tp = 0.0, med_cv = 0.0;
  for (const auto& name : list_presets()) {
    const auto model = make_preset(name);
    const int n = model->dof();
    Data d = model->make_data();
    std::vector<VecQ> qs;
    VecQ qd(n), v(n), a(n);
    for (int i = 0; i < n; ++i) {
      qd[i] = u(rng);
      v[i] = u(rng);
      a[i] = u(rng);
    }
    const bool bend_vector = name == "spatial2_sim_cv";
    VecQ qd_angle = qd;
    for (int k = 0; k < 16; ++k) {
      VecQ q(n);
      for (int i = 0; i < n; ++i) q[i] = (n > 6 ? 0.3 : 1.2) * u(rng) + 0.05;
      if (bend_vector) {  // drawn as (theta, phi) like spatial2_sim's, evaluated as bend vectors
        VecQ qv, qdv;
        bend_vector_state(q, qd_angle, qv, qdv);
        q = qv;
        if (k == 0) qd = qdv;
      }
      qs.push_back(q);
    }
    for (int k = 0; k < 200; ++k) model->compute_regressor(d, qs[static_cast<std::size_t>(k % 16)], qd, v, a);
    std::vector<double> t(static_cast<std::size_t>(reps));
    for (int k = 0; k < reps; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      model->compute_regressor(d, qs[static_cast<std::size_t>(k % 16)], qd, v, a);
      const auto t1 = std::chrono::steady_clock::now();
      sink = sink + d.Y(0, 0);
      t[static_cast<std::size_t>(k)] = std::chrono::duration<double, std::micro>(t1 - t0).count();
    }
    std::sort(t.begin(), t.end());
    const double med = t[t.size() / 2], p90 = t[t.size() * 9 / 10];
    if (name == "spatial2_sim") med_tp = med;
    if (name == "spatial2_sim_cv") med_cv = med;
    const char* bar = name.rfind("spatial2_sim", 0) == 0 ? "20" : (name == "planar3_sim" ? "8" : "-");
    std::printf("%-16s %5d %12.2f %12.2f %10s\n", name.c_str(), n, med, p90, bar);
    char buf[128];
    std::snprintf(buf, sizeof buf, ",\"%s\":%.3f", name.c_str(), med);
    json += buf;
  }
  if (med_tp > 0.0 && med_cv > 0.0) {
    std::printf("spatial2_sim_cv / spatial2_sim = %.3f (bar 1.5)\n", med_cv / med_tp);
    char buf[64];
    std::snprintf(buf, sizeof buf, ",\"cv_over_tp\":%.3f", med_cv / med_tp);
    json += buf;
  }
  json += "}";
  std::printf("%s\n", json.c_str());
  return sink == 12345.678 ? 1 : 0;
}
