// teleop_model: print a robot preset's h, J, Jdot, M, C, G, K q, B qdot and Theta at a
// configuration, for users checking their robot's parameters and workspace.
// Exit codes: 0 ok, 2 bad input (one line on stderr).
#include <cstdio>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "teleop/model/presets.hpp"

namespace {

using teleop::model::VecQ;

std::vector<double> parse_list(const std::string& text, const std::string& what) {
  std::vector<double> out;
  if (text.empty()) return out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (used == 0 || used != item.size()) throw std::invalid_argument(what + ": not a number: '" + item + "'");
    out.push_back(v);
  }
  return out;
}

template <class M>
nlohmann::json rows(const M& m) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    j.push_back(row);
  }
  return j;
}

template <class V>
nlohmann::json list(const V& v) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

template <class M>
void print_matrix(const char* name, const M& m) {
  std::printf("%s =\n", name);
  for (int r = 0; r < m.rows(); ++r) {
    std::printf("  ");
    for (int c = 0; c < m.cols(); ++c) std::printf(" %12.6g", m(r, c));
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Inspect a robot model preset: tip position, Jacobians, dynamics terms and Theta at q."};
  std::string preset, q_text, qdot_text, theta_text;
  bool json = false, list_only = false;
  app.add_option("--preset", preset, "preset name (see --list)");
  app.add_option("--q", q_text,
                 "configuration, comma separated (dof values); spatial PCC charts: spatial2_sim takes "
                 "[theta_1, phi_1, ...] (bend angle, bending plane), spatial2_sim_cv the bend vectors "
                 "[theta_1 cos phi_1, theta_1 sin phi_1, ...], regular at straight");
  app.add_option("--qdot", qdot_text, "velocity, comma separated (default zeros)");
  app.add_option("--theta", theta_text, "override the parameter vector Theta, comma separated");
  app.add_flag("--json", json, "print one JSON object");
  app.add_flag("--list", list_only, "list the preset names and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "teleop_model: " << e.what() << " (see --help)\n";
    return 2;
  }
  if (list_only) {
    for (const auto& n : teleop::model::list_presets()) std::cout << n << "\n";
    return 0;
  }
  try {
    if (preset.empty()) throw std::invalid_argument("--preset is required (see --list)");
    auto model = teleop::model::make_preset(preset);
    const int n = model->dof();
    const auto qv = parse_list(q_text, "--q");
    if (static_cast<int>(qv.size()) != n) {
      throw std::invalid_argument("--q: wrong size for " + preset + ": expected " + std::to_string(n) + ", got " +
                                  std::to_string(qv.size()));
    }
    auto qdv = parse_list(qdot_text, "--qdot");
    if (qdot_text.empty()) qdv.assign(static_cast<std::size_t>(n), 0.0);
    if (static_cast<int>(qdv.size()) != n) {
      throw std::invalid_argument("--qdot: wrong size for " + preset + ": expected " + std::to_string(n) + ", got " +
                                  std::to_string(qdv.size()));
    }
    if (!theta_text.empty()) {
      const auto tv = parse_list(theta_text, "--theta");
      if (static_cast<int>(tv.size()) != model->num_params()) {
        throw std::invalid_argument("--theta: wrong size for " + preset + ": expected " +
                                    std::to_string(model->num_params()) + ", got " + std::to_string(tv.size()));
      }
      teleop::model::VecP theta(model->num_params());
      for (int i = 0; i < theta.size(); ++i) theta[i] = tv[static_cast<std::size_t>(i)];
      model = model->with_params(theta);
    }
    VecQ q(n), qd(n);
    for (int i = 0; i < n; ++i) {
      q[i] = qv[static_cast<std::size_t>(i)];
      qd[i] = qdv[static_cast<std::size_t>(i)];
    }
    auto d = model->make_data();
    model->compute_dynamics(d, q, qd);
    nlohmann::json names = nlohmann::json::array();
    for (const auto& s : model->param_names()) names.push_back(s);
    if (json) {
      nlohmann::json out;
      out["preset"] = preset;
      out["dof"] = n;
      out["theta_names"] = names;
      out["theta"] = list(model->params());
      out["h"] = list(d.h);
      out["J"] = rows(d.J);
      out["Jdot"] = rows(d.Jdot);
      out["M"] = rows(d.M);
      out["C"] = rows(d.C);
      out["G"] = list(d.G);
      out["Kq"] = list(d.Kq);
      out["Bqdot"] = list(d.Bqdot);
      std::cout << out.dump() << "\n";
      return 0;
    }
    std::printf("preset %s: dof %d, task %d, bodies %d\n", preset.c_str(), n, model->task_dim(), model->num_bodies());
    std::printf("Theta:");
    const auto th = model->params();
    for (int i = 0; i < th.size(); ++i) {
      std::printf(" %s=%g", model->param_names()[static_cast<std::size_t>(i)].c_str(), th[i]);
    }
    std::printf("\n");
    print_matrix("h^T", d.h.transpose());
    print_matrix("J", d.J);
    print_matrix("Jdot", d.Jdot);
    print_matrix("M", d.M);
    print_matrix("C", d.C);
    print_matrix("G^T", d.G.transpose());
    print_matrix("(K q)^T", d.Kq.transpose());
    print_matrix("(B qdot)^T", d.Bqdot.transpose());
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "teleop_model: " << e.what() << "\n";
    return 2;
  }
}
