# Torque -> PWM calibration (2.6.1.3): per compartment tau = c0 + c1 u + c2 u^2 + c3 u^3,
# u = duty in [0, 1], tau [Nm] = stiffness * steady curvature. a: tau > 0, b: tau < 0.
# fitted by teleop_calibrate from teleop_pneumatic_emulator --step-response-csv (default plant)
stiffness: 1
torque_deadband: 0
segments:
  - a:
      coefficients: [-0.002318203049, 2.123498248, -1.848562585, 0.5979631235]
      duty_min: 0
      duty_max: 1
    b:
      coefficients: [-0.002771453986, 1.869667502, -1.613112599, 0.5136037685]
      duty_min: 0
      duty_max: 1
  - a:
      coefficients: [-0.006912202517, 2.162763485, -1.936490711, 0.6485921911]
      duty_min: 0
      duty_max: 1
    b:
      coefficients: [-0.005024387063, 1.897487493, -1.680888578, 0.5598899573]
      duty_min: 0
      duty_max: 1
  - a:
      coefficients: [-0.002162362126, 2.107451905, -1.823973207, 0.5894081274]
      duty_min: 0
      duty_max: 1
    b:
      coefficients: [-0.0006234954545, 1.87884321, -1.665040676, 0.5579616356]
      duty_min: 0
      duty_max: 1
