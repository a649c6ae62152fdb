stiffness: 1.0
torque_deadband: 0.05
segments:
  - a: {coefficients: [0, 2.0, -0.5, 0.1], duty_min: 0.1, duty_max: 0.9}
    b: {coefficients: [0.01, 1.5, 0, 0], duty_min: 0.05, duty_max: 1}
