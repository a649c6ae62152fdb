# Ch. 2.5.3.1: ATSBT in simulation: planar 2-link leader (elbow2_sim: [1.55, 1.45] m, 1 kg)
# and a 3-segment soft follower controlled with the augmented model (Theta_s = [m_1, m_2,
# m_3, m_e, k, d], Theta_s(0) = 1). Values from SEED_NOTES 5 / the text unless marked "chosen".
# Truth plant: the augmented model with its true parameters [1, 1, 1, 0.05, 0.5, 0.2].
# The text's FEM plant (2.5.1) is one --set away:
#   --set 'follower.plant_model={preset: fem3_sim}'
# but under 1 kHz sampled control that run diverges within 4 ms, with the explicit and the
# implicit law alike (docs/control.md "Discrete time"). The FEM also lacks the 0.05 kg tip mass.
# chosen leader prediction_params: Theta_m(0) = [1, 1, 1] of the minimal set (A.3) is not a
# physical inertia (M(q_2 = 0) = [[3, 2], [2, 1]] is indefinite), so the implicit step could
# not predict with it (it would hold the explicit law every period); 0.8x the preset's set is.
# The adaptive estimate itself still starts at Theta_m(0).
name: planar_atsbt_sim
description: ATSBT (2.4) with an FEM truth plant and the curvature-limit sub-task (A.4.2).
duration_s: 30                 # chosen: the text's schedule ends in free motion at 20 s
control_rate_hz: 1000
plant_rate_hz: 2000            # chosen
integrator: implicit_damping   # chosen: stable for the stiff FEM links as well (I ~ 4e-4 kg m^2, d 1.2)
law: atsbt
discretization: implicit       # the laws' damping and robust terms at the end of each period (docs/control.md)
gains: {lambda: 10.0, k_r: 1.0, k_J: 1.0}
delay: {leader_to_follower_s: 0.004, follower_to_leader_s: 0.004}   # chosen: the Ch. 2 lab delay

leader:
  model: {preset: elbow2_sim}   # true Theta = A.3 minimal set of the preset
  q0: [0.7853981633974483, 0.7853981633974483]
  K: 1
  theta0: [1.0, 1.0, 1.0]       # Theta_m(0)
  prediction_params: [3.1233, 0.899, 0.5607]   # chosen, see header
  adaptive: {Gamma: 0.75}

follower:
  model: {preset: augmented3_sim}
  q0: [0.7853981633974483, -0.7853981633974483, 0.5235987755982988]
  K: 1
  theta0: [1, 1, 1, 1, 1, 1]    # Theta_s(0)
  adaptive: {Gamma: 0.75}
  subtasks:
    # limits of 2.5.3.2 (the 2.5.3.1 figure's limits are not printed); gain chosen
    curvature_limits:
      gain: 1.0
      limits:
        - {index: 1, min: -3.141592653589793, max: 3.141592653589793}
        - {index: 2, min: -1.5707963267948966, max: 1.5707963267948966}

operator:
  stiffness: 50
  damping: 50
  schedule:
    - {start_s: 5, end_s: 12, target: [-1.0, 1.0]}
    - {start_s: 12, end_s: 20, target: [1.0, 2.0]}

output: {log_rate_hz: 100, plots: true}
