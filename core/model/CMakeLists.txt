# core/model: robot models (h, J, Jdot, M, C, G, K, B, regressor Y). Pure computation.
add_library(teleop_model STATIC
  src/quadrature.cpp
  src/basis_model.cpp
  src/elbow2.cpp
  src/spatial_pcc.cpp
  src/spatial_segment.cpp
  src/elbow3.cpp
  src/presets.cpp
  src/planar_pcc.cpp
  src/augmented.cpp
  src/fem_plant.cpp
)
add_library(teleop::model ALIAS teleop_model)
target_include_directories(teleop_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_model PUBLIC Eigen3::Eigen)
teleop_warnings(teleop_model)
