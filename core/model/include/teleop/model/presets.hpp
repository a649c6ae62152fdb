// The robots of the dissertation's scenarios by name (SEED_NOTES section 5), so every
// component (controllers, simulator, monitors, teleop_model) builds the same model.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "teleop/model/augmented.hpp"
#include "teleop/model/elbow2.hpp"
#include "teleop/model/elbow3.hpp"
#include "teleop/model/fem_plant.hpp"
#include "teleop/model/model.hpp"
#include "teleop/model/planar_pcc.hpp"
#include "teleop/model/spatial_pcc.hpp"

namespace teleop::model {

// Names accepted by make_preset, in a stable order.
[[nodiscard]] const std::vector<std::string>& list_presets();

// The preset with its true parameters. Throws std::invalid_argument naming the unknown
// preset and the known ones.
[[nodiscard]] std::unique_ptr<Model> make_preset(std::string_view name);

// The nominal (or initial-estimate) Theta^0 the dissertation's controllers start from, if
// it gives one for this robot.
[[nodiscard]] std::optional<VecP> preset_nominal_theta(std::string_view name);

// Parameter structs behind the presets, for scenarios that change one field (e.g. the
// elbow3 link radius or the quadrature order).
[[nodiscard]] Elbow2Params elbow2_sim_params();
[[nodiscard]] Elbow2Params elbow2_exp_params();
[[nodiscard]] Elbow3Params elbow3_sim_params();
[[nodiscard]] SpatialPccParams spatial2_sim_params();
[[nodiscard]] SpatialPccParams spatial2_sim_cv_params();  // the same robot, bend-vector chart
[[nodiscard]] PlanarPccParams planar3_sim_params();
[[nodiscard]] PlanarPccParams planar3_exp_params();
[[nodiscard]] AugmentedParams augmented3_sim_params();
[[nodiscard]] FemPlantParams fem3_sim_params();

}  // namespace teleop::model
