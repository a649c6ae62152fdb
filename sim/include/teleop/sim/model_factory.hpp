// Builds the robots a scenario names. Presets come from core/model (make_preset); tests
// and tools can register extra builders under their own names.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "teleop/model/model.hpp"
#include "teleop/sim/scenario.hpp"

namespace teleop::sim {

using ModelBuilder = std::function<std::unique_ptr<model::Model>(const std::map<std::string, double>& options)>;

// Adds (or replaces) a named builder; takes precedence over core/model presets.
void register_model(const std::string& name, ModelBuilder builder);

// The robot with the preset's geometry and spec.params as its true Theta (if given).
// Throws ScenarioError naming the preset, an unknown option or a wrong parameter count.
std::unique_ptr<model::Model> make_model(const ModelSpec& spec, const std::string& where);

}  // namespace teleop::sim
