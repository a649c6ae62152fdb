#include "teleop/sim/model_factory.hpp"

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
std::unique_ptr<model::Model> from_core_presets(const ModelSpec& spec, const std::string& where) {
  if (!spec.options.empty())
    throw ScenarioError(where + ".options." + spec.options.begin()->first + ": preset '" + spec.preset +
                        "' takes no options here");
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
    m = m->with_params(th);
  }
  return m;
}

}  // namespace teleop::sim
