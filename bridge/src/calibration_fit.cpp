#include "teleop/bridge/calibration_fit.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace teleop::bridge {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(trim(cell));
  return out;
}

}  // namespace

std::vector<StepSample> read_step_csv(const std::string& path, double duty_scale) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::vector<StepSample> out;
  std::string line;
  int lineno = 0;
  bool header = false;
  int col_seg = -1, col_comp = -1, col_duty = -1, col_curv = -1;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto cells = split(t);
    auto where = [&](const std::string& why) { return path + ":" + std::to_string(lineno) + ": " + why; };
    if (!header) {
      for (int i = 0; i < static_cast<int>(cells.size()); ++i) {
        if (cells[i] == "segment") col_seg = i;
        if (cells[i] == "compartment") col_comp = i;
        if (cells[i] == "duty") col_duty = i;
        if (cells[i] == "curvature") col_curv = i;
      }
      if (col_seg < 0 || col_comp < 0 || col_duty < 0 || col_curv < 0)
        throw std::runtime_error(where("header must name segment, compartment, duty, curvature"));
      header = true;
      continue;
    }
    const int need = std::max({col_seg, col_comp, col_duty, col_curv}) + 1;
    if (static_cast<int>(cells.size()) < need)
      throw std::runtime_error(where("expected " + std::to_string(need) + " columns"));
    StepSample s;
    try {
      std::size_t used = 0;
      s.segment = std::stoi(cells[static_cast<std::size_t>(col_seg)], &used);
      s.duty = std::stod(cells[static_cast<std::size_t>(col_duty)]) / duty_scale;
      s.curvature = std::stod(cells[static_cast<std::size_t>(col_curv)]);
    } catch (const std::exception&) {
      throw std::runtime_error(where("segment, duty and curvature must be numbers"));
    }
    const std::string c = cells[static_cast<std::size_t>(col_comp)];
    if (c == "a" || c == "A")
      s.compartment = 'a';
    else if (c == "b" || c == "B")
      s.compartment = 'b';
    else
      throw std::runtime_error(where("compartment must be a or b, got '" + c + "'"));
    if (s.segment < 0) throw std::runtime_error(where("segment must be >= 0"));
    if (!(s.duty >= 0 && s.duty <= 1))
      throw std::runtime_error(where("duty outside [0, 1] (use --duty-percent for %)"));
    if (!std::isfinite(s.curvature)) throw std::runtime_error(where("curvature not finite"));
    out.push_back(s);
  }
  if (!header) throw std::runtime_error(path + ": empty file (no header)");
  if (out.empty()) throw std::runtime_error(path + ": no data rows");
  return out;
}

FitResult fit_calibration(const std::vector<StepSample>& samples, double stiffness, double duty_min) {
  if (!(stiffness > 0)) throw std::runtime_error("stiffness must be > 0");
  std::map<std::pair<int, char>, std::vector<const StepSample*>> groups;
  int max_segment = -1;
  for (const auto& s : samples) {
    groups[{s.segment, s.compartment}].push_back(&s);
    max_segment = std::max(max_segment, s.segment);
  }
  FitResult r;
  r.calibration.stiffness = stiffness;
  r.calibration.segments.resize(static_cast<std::size_t>(max_segment + 1));
  for (int seg = 0; seg <= max_segment; ++seg) {
    for (char comp : {'a', 'b'}) {
      const auto it = groups.find({seg, comp});
      const std::string name = "segment " + std::to_string(seg) + " compartment " + comp;
      if (it == groups.end()) throw std::runtime_error(name + ": no samples");
      const auto& pts = it->second;
      std::set<double> duties;
      for (auto* p : pts) duties.insert(p->duty);
      if (duties.size() < 4) throw std::runtime_error(name + ": need at least 4 distinct duties for a cubic");
      // tau = k theta_ss (2.6.1.3); compartment b bends the other way, so its torque magnitude
      // is -k theta_ss.
      Eigen::MatrixXd v(static_cast<Eigen::Index>(pts.size()), 4);
      Eigen::VectorXd tau(static_cast<Eigen::Index>(pts.size()));
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const double u = pts[i]->duty;
        v.row(static_cast<Eigen::Index>(i)) << 1.0, u, u * u, u * u * u;
        tau[static_cast<Eigen::Index>(i)] = stiffness * (comp == 'a' ? pts[i]->curvature : -pts[i]->curvature);
      }
      if (!(*duties.rbegin() > duty_min)) throw std::runtime_error(name + ": no duty above duty_min");
      const Eigen::Vector4d c = v.colPivHouseholderQr().solve(tau);
      CompartmentCalibration cc;
      cc.coefficients = {c[0], c[1], c[2], c[3]};
      cc.duty_min = duty_min;
      cc.duty_max = *duties.rbegin();
      CompartmentFitReport rep;
      rep.segment = seg;
      rep.compartment = comp;
      rep.samples = static_cast<int>(pts.size());
      rep.rms_residual_nm = std::sqrt((v * c - tau).squaredNorm() / static_cast<double>(pts.size()));
      for (int k = 0; k < 100; ++k) {
        const double u = cc.duty_min + (cc.duty_max - cc.duty_min) * k / 99.0;
        if (c[1] + 2 * c[2] * u + 3 * c[3] * u * u < 0) rep.monotonic = false;
      }
      (comp == 'a' ? r.calibration.segments[static_cast<std::size_t>(seg)].a
                   : r.calibration.segments[static_cast<std::size_t>(seg)].b) = cc;
      r.reports.push_back(rep);
    }
  }
  (void)TorqueToPwm(r.calibration);  // throws if a fit has no usable range
  return r;
}

}  // namespace teleop::bridge
