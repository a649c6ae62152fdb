// Calibration fit (2.6.1.3) end to end on the emulated plant: step responses -> cubic fits ->
// inverse map; the duty it picks for a torque holds the plant at tau / k.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "teleop/bridge/calibration_fit.hpp"
#include "teleop/emulators/pneumatic_plant.hpp"

namespace tb = teleop::bridge;
namespace em = teleop::emulators;

namespace {

double steady_curvature(em::PneumaticPlant& plant, int seg, double signed_duty) {
  plant.reset();
  std::vector<std::uint16_t> duty(6, 0);
  const auto u = static_cast<std::uint16_t>(std::abs(signed_duty) * 10000 + 0.5);
  duty[static_cast<std::size_t>(2 * seg + (signed_duty < 0 ? 1 : 0))] = u;
  plant.step(3.0, duty);
  return plant.curvature()[static_cast<std::size_t>(seg)];
}

}  // namespace

TEST(CalibrationFit, InverseMapHoldsPlantAtTorqueOverStiffness) {
  em::PneumaticPlantConfig pc;
  pc.hysteresis_rad = 0.0;  // hysteresis is what the closed loop must absorb; test the map
  // Pinned: the cubic's residual on the exponential valve curve scales with the capacity (the
  // defaults, 2.4 / 2.2 Nm, give up to 0.012 rad at k = 1); the tolerance below is for these.
  pc.torque_a_nm = 0.9;
  pc.torque_b_nm = 0.8;
  em::PneumaticPlant plant(pc);
  std::vector<tb::StepSample> samples;
  for (int seg = 0; seg < 3; ++seg)
    for (char comp : {'a', 'b'})
      for (int k = 0; k <= 10; ++k) {
        const double u = k / 10.0;
        samples.push_back({seg, comp, u, steady_curvature(plant, seg, comp == 'a' ? u : -u)});
      }
  const auto fit = tb::fit_calibration(samples, pc.stiffness);
  for (const auto& r : fit.reports) {
    EXPECT_LT(r.rms_residual_nm, 0.01) << r.segment << r.compartment;
    EXPECT_TRUE(r.monotonic);
  }
  const tb::TorqueToPwm map(fit.calibration);
  for (int seg = 0; seg < 3; ++seg) {
    for (double tau : {-0.6, -0.3, -0.1, 0.1, 0.4, 0.8}) {
      const double duty = map.duty(seg, tau);
      EXPECT_EQ(duty > 0, tau > 0);
      EXPECT_NEAR(steady_curvature(plant, seg, duty), tau / pc.stiffness, 0.01) << seg << " " << tau;
    }
  }
}

TEST(CalibrationFit, NeedsFourDistinctDutiesPerCompartment) {
  std::vector<tb::StepSample> s = {{0, 'a', 0.1, 0.1},  {0, 'a', 0.2, 0.2},  {0, 'a', 0.3, 0.3}, {0, 'b', 0.1, -0.1},
                                   {0, 'b', 0.2, -0.2}, {0, 'b', 0.3, -0.3}, {0, 'b', 0.4, -0.4}};
  try {
    (void)tb::fit_calibration(s, 1.0);
    FAIL() << "fit accepted 3 duties";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("segment 0 compartment a"), std::string::npos) << e.what();
  }
}

TEST(CalibrationCsv, ErrorsNameFileAndLine) {
  const auto p = (std::filesystem::temp_directory_path() / ("steps" + std::to_string(::getpid()) + ".csv")).string();
  std::ofstream(p) << "segment,compartment,duty,curvature\n0,a,0.5,0.3\n0,c,0.5,0.3\n";
  try {
    (void)tb::read_step_csv(p);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p + ":3: compartment must be a or b"), std::string::npos) << e.what();
  }
  std::ofstream(p) << "segment,compartment,duty,curvature\n0,a,50,0.3\n";
  EXPECT_NO_THROW((void)tb::read_step_csv(p, 100.0));
  EXPECT_THROW((void)tb::read_step_csv(p, 1.0), std::runtime_error);
}
