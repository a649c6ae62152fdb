#include "teleop/sim/model_factory.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

#if __has_include("teleop/model/presets.hpp")
#include "teleop/model/presets.hpp"
#define TELEOP_SIM_HAVE_PRESETS 1
#endif

namespace teleop::sim {

namespace {
std::map<std::string, ModelBuilder>& registry() {
  static std::map<std::string, ModelBuilder> r;
  return r;
}
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
#ifdef TELEOP_SIM_HAVE_PRESETS
// An integer option: a whole number in lo..hi (casting a larger double to int is undefined, and a
// huge quadrature order would take hours to build).
int int_option(const std::string& where, const std::string& key, double v, int lo, int hi) {
  if (!(v >= lo && v <= hi) || v != std::floor(v))
    throw ScenarioError(where + ".options." + key + ": must be a whole number in " + std::to_string(lo) + ".." +
                        std::to_string(hi) + ", got " + std::to_string(v));
  return static_cast<int>(v);
}
// Options a scenario may set on a core/model preset (fields of its parameter struct).
std::unique_ptr<model::Model> from_core_presets(const ModelSpec& spec, const std::string& where) {
  auto unknown = [&](const std::string& key, const std::string& known) {
    throw ScenarioError(where + ".options." + key + ": unknown option for preset '" + spec.preset +
                        "' (known: " + (known.empty() ? std::string("none") : known) + ")");
  };
  if (spec.preset == "elbow3_sim") {
    auto p = model::elbow3_sim_params();
    for (const auto& [k, v] : spec.options) {
      if (k == "link_radius")
        p.link_radius = v;
      else if (k == "alpha_base")
        p.alpha_base = v;
      else if (k == "phi_base")
        p.phi_base = v;
      else
        unknown(k, "link_radius, alpha_base, phi_base");
    }
    return std::make_unique<model::Elbow3>(spec.preset, p);
  }
  if (spec.preset == "spatial2_sim" || spec.preset == "spatial2_sim_cv") {
    auto p = spec.preset == "spatial2_sim" ? model::spatial2_sim_params() : model::spatial2_sim_cv_params();
    for (const auto& [k, v] : spec.options) {
      if (k == "quadrature_order")
        p.quadrature_order = int_option(where, k, v, 1, 100);
      else if (k == "alpha_base")
        p.alpha_base = v;
      else if (k == "phi_base")
        p.phi_base = v;
      else if (k == "chart") {
        // Options are numbers: 0 = (theta, phi), 1 = bend vector theta (cos phi, sin phi).
        if (v != 0.0 && v != 1.0)
          throw ScenarioError(where + ".options.chart: must be 0 (theta, phi) or 1 (bend vector), got " +
                              std::to_string(v));
        p.chart = v == 1.0 ? model::PccChart::kBendVector : model::PccChart::kBendAngle;
      } else
        unknown(k, "quadrature_order, alpha_base, phi_base, chart");
    }
    return std::make_unique<model::SpatialPcc>(spec.preset, p);
  }
  if (spec.preset == "planar3_sim" || spec.preset == "planar3_exp") {
    auto p = spec.preset == "planar3_sim" ? model::planar3_sim_params() : model::planar3_exp_params();
    for (const auto& [k, v] : spec.options) {
      if (k == "quadrature_order")
        p.quadrature_order = int_option(where, k, v, 1, 100);
      else if (k == "base_angle")
        p.base_angle = v;
      else
        unknown(k, "quadrature_order, base_angle");
    }
    return std::make_unique<model::PlanarPcc>(spec.preset, p);
  }
  if (spec.preset == "fem3_sim") {
    auto p = model::fem3_sim_params();
    for (const auto& [k, v] : spec.options) {
      if (k == "links_per_segment")
        p.links_per_segment = int_option(where, k, v, 1, model::kMaxDof);
      else if (k == "base_angle")
        p.base_angle = v;
      else
        unknown(k, "links_per_segment, base_angle");
    }
    return std::make_unique<model::FemPlant>(spec.preset, p);
  }
  if (spec.preset == "augmented3_sim") {
    auto p = model::augmented3_sim_params();
    for (const auto& [k, v] : spec.options) {
      if (k == "tip_mass")
        p.tip_mass = v;
      else if (k == "base_angle")
        p.base_angle = v;
      else
        unknown(k, "tip_mass, base_angle");
    }
    return std::make_unique<model::Augmented>(spec.preset, p);
  }
  if (!spec.options.empty()) unknown(spec.options.begin()->first, "");
  return model::make_preset(spec.preset);
}
#endif
}  // namespace

void register_model(const std::string& name, ModelBuilder builder) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  registry()[name] = std::move(builder);
}

std::unique_ptr<model::Model> make_model(const ModelSpec& spec, const std::string& where) {
  std::unique_ptr<model::Model> m;
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    auto it = registry().find(spec.preset);
    if (it != registry().end()) m = it->second(spec.options);
  }
  if (!m) {
#ifdef TELEOP_SIM_HAVE_PRESETS
    try {
      m = from_core_presets(spec, where);
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(where + ".preset: " + e.what());
    }
#else
    throw ScenarioError(where + ".preset: unknown model '" + spec.preset + "' (core/model presets not available)");
#endif
  }
  if (!spec.params.empty()) {
    if (static_cast<int>(spec.params.size()) != m->num_params())
      throw ScenarioError(where + ".params: expected " + std::to_string(m->num_params()) + " entries, got " +
                          std::to_string(spec.params.size()));
    model::VecP th(m->num_params());
    for (int i = 0; i < m->num_params(); ++i) th[i] = spec.params[static_cast<std::size_t>(i)];
    try {
      m = m->with_params(th);  // the model checks its parameters (e.g. a segment length <= 0)
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(where + ".params: " + e.what());
    }
  }
  return m;
}

}  // namespace teleop::sim
