# Ch. 4.6: the planar RTSBT experiment, simulated: virtual 2-DoF leader (elbow2_exp) and a
# 3-segment planar soft follower (planar3_exp: L 0.125 m, m 0.080 kg, k 0.75, d 0.2),
# T = 0.04 s each way. Values from SEED_NOTES 5 unless marked "chosen" or "derived".
#
# derived gamma: ||Theta_s^0 - Theta_s|| = ||[0.42, 0.42, 0.42, 1.25, 0.8]|| = 1.653 -> gamma_s = 1.7;
#                ||Theta_r^0 - Theta_r|| = ||[0.15, 0.15, 0.002, 0.002]||  = 0.212 -> gamma_r = 0.25.
# chosen epsilon: 0.01 on both sides, as in 4.5 (the text gives none). The u.u.b. radius
#                grows with epsilon*gamma (xi = sum eps_i gamma_i / 4 = 0.0049 here).
# chosen prediction_params (follower): the implicit law (docs/control.md, "Discrete time")
#                predicts each period with a model that must not overstate the plant's inertia
#                and damping by about 2x or more; the text's Theta_s^0 overstates them 6x and 5x
#                (the step then diverges at 57 ms). A model identified within 50 % (here 1.5x the
#                truth) is what a rig gives (masses weighed, k and beta from step responses);
#                0.1x-2.5x all give the same run (sync rms 9.1 mm over 20 s).
# actuator (disabled): with the implicit law this follower runs at 1 kHz without actuator
#                dynamics (the explicit law diverges within 4 ms). The block below is the
#                pneumatic-like lag the explicit law needed; enable it with
#                --set follower.actuator.enabled=true --set follower.discretization=explicit:
#                the implicit step assumes the command acts within the period, which a 50 ms lag
#                with 10 ms dead time denies. With it the 4.6 gains limit-cycle against the lag
#                (torque variation ~800 Nm/s); planar_rtsbt_rig.yaml has gains for that loop.
name: planar_rtsbt_exp
description: Planar RTSBT (4.6) at 1 kHz with the implicit law (an actuator model is one --set away).
duration_s: 80
control_rate_hz: 1000
plant_rate_hz: 1000           # chosen: 1 plant step per tick; 2 kHz gives the same phase errors (0.3 mm)
integrator: implicit_damping  # chosen: B/M ~ 2e4 1/s would need RK4 above 10 kHz (see docs/sim.md)
law: rtsbt
discretization: implicit      # the laws' damping and robust terms at the end of each period (docs/control.md)
gains: {lambda: 1.0, k_r: 1.0, k_J: 5.0}
delay: {leader_to_follower_s: 0.04, follower_to_leader_s: 0.04}

leader:
  model: {preset: elbow2_exp, params: [0.2, 0.2, 0.003, 0.003]}   # Theta_r = [m_1, m_2, I_1, I_2]
  q0: [1.066, 1.01]              # chosen: tip at [0, 0.35], near the follower's
  K: 2
  theta0: [0.05, 0.05, 0.001, 0.001]
  robust: {gamma: 0.25, epsilon: 0.01}
  adaptive: {Gamma: 0.1}         # 4.6 comparison gain (law: atsbt)

follower:
  model:
    preset: planar3_exp
    params: [0.08, 0.08, 0.08, 0.75, 0.2]   # Theta_s = [m_1, m_2, m_3, k, d]
    options: {quadrature_order: 6}          # chosen (speed); phase errors unchanged vs 10
  q0: [0.1, 0.1, 0.1]            # chosen
  K: 2
  theta0: [0.5, 0.5, 0.5, 2.0, 1.0]
  robust: {gamma: 1.7, epsilon: 0.01}
  adaptive: {Gamma: 0.1}
  prediction_params: [0.12, 0.12, 0.12, 1.125, 0.3]   # chosen: 1.5x the truth, see header
  actuator: {enabled: false, time_constant_s: 0.05, dead_time_s: 0.01, rate_limit_per_s: 20}   # see header
  subtasks:
    posture: {gain: 0.5, q_rest: [0.0, 0.0, 0.0]}   # chosen: keeps the 1-D null space from drifting

operator:
  stiffness: 150
  damping: 150
  force_max: 10                  # chosen: not given for 4.6
  schedule:
    - {start_s: 5, end_s: 15, target: [0.0, 0.3]}
    - {start_s: 20, end_s: 30, target: [0.1, 0.3]}
    - {start_s: 35, end_s: 45, target: [0.1, 0.2]}
    - {start_s: 50, end_s: 60, target: [0.2, 0.2]}
    - {start_s: 65, end_s: 75, target: [0.2, 0.2]}

output: {log_rate_hz: 100, plots: true}
