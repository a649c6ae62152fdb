# Ch. 3.4, scenario 2: robust task-space tracking without a leader. Planar 3-segment soft
# robot (planar3_sim: L 1 m, D 0.05 m, rho 5 kg, k 0.5, beta 0.05) tracks a circle whose x
# frequency and offset change at 11 s and change back at 30 s. Values from the text unless
# marked "chosen". The truth plant is the PCC model itself with true parameters (the text's
# 2.5.1 FEM has 1 kg segments, not these).
name: planar_robust_tracking
description: Robust tracking (3.3) of the scenario-2 reference, gamma 2.5, epsilon 0.1.
mode: tracking
duration_s: 40                 # chosen
control_rate_hz: 1000
plant_rate_hz: 2000            # chosen
integrator: implicit_damping   # chosen
law: rtsbt
gains: {lambda: 12.0, k_r: 0.0, k_J: 0.0}   # (3.2)-(3.4): Lambda = 12, no coordinating torque

follower:
  model: {preset: planar3_sim, params: [5.0, 5.0, 5.0, 0.5, 0.05]}   # Theta = [m_1, m_2, m_3, k, d]
  q0: [0.3, 0.3, 0.3]           # chosen
  K: 1
  theta0: [4.0, 4.0, 4.0, 0.5, 1.0]
  robust: {gamma: 2.5, epsilon: 0.1}
  adaptive: {Gamma: 2.0}        # the 3.4 adaptive comparison (law: atsbt)
  subtasks:
    posture: {gain: 0.2, q_rest: [0.3, 0.3, 0.3]}   # chosen: 1-D null space, keeps it from drifting

reference:
  segments:
    - {start_s: 0, offset: [-0.9, 1.6], sin_amp: [0.8, 0.0], cos_amp: [0.0, 0.6], omega: [1.5707963267948966, 1.5707963267948966]}
    - {start_s: 11, offset: [0.5, 1.6], sin_amp: [0.8, 0.0], cos_amp: [0.0, 0.6], omega: [2.5132741228718345, 1.5707963267948966]}
    - {start_s: 30, offset: [-0.9, 1.6], sin_amp: [0.8, 0.0], cos_amp: [0.0, 0.6], omega: [1.5707963267948966, 1.5707963267948966]}

output: {log_rate_hz: 100, plots: true}
