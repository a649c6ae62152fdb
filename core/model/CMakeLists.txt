# core/model: robot models (h, J, Jdot, M, C, G, K, B, regressor Y). Pure computation.
add_library(teleop_model INTERFACE)
add_library(teleop::model ALIAS teleop_model)
target_include_directories(teleop_model INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_model INTERFACE Eigen3::Eigen)
