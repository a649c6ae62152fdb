# Torque -> PWM calibration (2.6.1.3): per compartment tau = c0 + c1 u + c2 u^2 + c3 u^3,
# u = duty in [0, 1], tau [Nm] = stiffness * steady curvature. a: tau > 0, b: tau < 0.
# Fitted from the emulated rig (docs/hil.md: compartments 2.4 / 2.2 Nm at full supply, k 0.75):
#   teleop_pneumatic_emulator --scenario sim/scenarios/planar_rtsbt_rig.yaml --step-response-csv steps.csv
#   teleop_calibrate steps.csv -k 0.75 -o bridge/config/calibration_emulated.yaml
# The stand-in plant (no --scenario) has the same compartments, so this map serves it too.
stiffness: 0.75
torque_deadband: 0
segments:
  - a:
      coefficients: [0.008299331649, 6.071854785, -5.750224919, 2.06783358]
      duty_min: 0
      duty_max: 1
    b:
      coefficients: [0.00742130785, 5.561940365, -5.266983138, 1.89253361]
      duty_min: 0
      duty_max: 1
  - a:
      coefficients: [0.004853611731, 6.101280375, -5.816229187, 2.105870527]
      duty_min: 0
      duty_max: 1
    b:
      coefficients: [0.005730785927, 5.58274895, -5.317765953, 1.927240457]
      duty_min: 0
      duty_max: 1
  - a:
      coefficients: [0.00841712153, 6.059741452, -5.731715503, 2.061401289]
      duty_min: 0
      duty_max: 1
    b:
      coefficients: [0.009031894406, 5.568728584, -5.305826399, 1.925767483]
      duty_min: 0
      duty_max: 1
