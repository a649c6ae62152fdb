# The planar RTSBT experiment (4.6) as the HIL rig runs it: the same robots, operator and
# schedule as planar_rtsbt_exp.yaml, with gains, nominal parameters and an actuator model that
# work on BOTH `--plant sim` and the emulated pneumatic rig (teleop_pneumatic_emulator
# --scenario THIS_FILE, docs/hil.md). Values from SEED_NOTES 5 unless marked "chosen"/"derived".
#
# Why the 4.6 gains do not carry over: the follower is damping-dominated (B/M ~ 2e4 1/s, so
# beta qdot + k q ~ tau), which turns every velocity gain into torque feedback through the
# plant, G ~ (K_s + (k_r + k_J) ||J||^2) / beta ~ (2 + 6 * 0.22) / 0.2 ~ 17 with planar_rtsbt_exp's
# gains. Against 80 ms of pressure lag and 20 ms of valve dead time (more on the rig: 100 Hz
# duties, 120 Hz motion capture, the estimator's velocity filter) that loop limit-cycles at
# ~25 Hz with 3-6 Nm swings (planar_rtsbt_exp does, in sim too); the rig's 100 Hz duty stream
# cannot reproduce such a cycle, so sim and rig cannot agree. Here G ~ (0.1 + 2 * 0.22) / 0.2 ~ 3
# at the most, and the loop is smooth (torque changes ~0.002 Nm per 10 ms) on both plants.
#
# chosen K_s = 0.1, k_J = 1: keep the loop smooth with up to 100 ms of dead time in sim (10 s
#                sync rms 6.0 / 6.7 mm at 20 / 100 ms; 24 mm at 150 ms), so the rig's extra delay
#                (100 Hz duties, 120 Hz motion capture, the alpha-beta velocity) is covered.
#                K_s = 0.3 was smooth in sim up to 50 ms but oscillated at ~0.7 Hz on the
#                emulated rig (hw rms 38 mm); K_s = 0.2 fails at 100 ms in sim.
# chosen theta0 [0.1, 0.1, 0.1, 0.8, 0.25]: the rig's nominal Theta_s is identified, not guessed:
#                k from the calibration's step responses (tau = k theta_ss, 2.6.1.3), beta from
#                their time constant (beta / k), masses weighed; ~25 % errors assumed. With the
#                4.6 nominal k^ = 2 against the true 0.75 the law feeds back +1.25 q (a negative
#                stiffness), which the small gains here cannot hold: the arm curls up to 5-8 rad.
# derived gamma: ||Theta_s^0 - Theta_s|| = ||[0.02, 0.02, 0.02, 0.05, 0.05]|| = 0.078 -> 0.1.
# chosen epsilon_s = 1: the robust term stays linear (inside the layer) instead of switching
#                against the lag; xi grows to sum eps gamma / 4 = 0.027 (reported by the monitor).
# chosen actuator: the emulated pneumatics, one description for both plants. The emulator takes
#                its valve dead time and pressure lag from this block (the lag of A minus B is
#                the compartments' common first-order lag); the rate limit is the board's duty
#                slew (10 /s of full duty, ~20-30 Nm/s at the duties steady tracking uses).
# chosen limits.tau_max = 2 Nm: the targets near the base need curvatures up to 2 rad, i.e.
#                k q = 1.5 Nm in steady tracking; the emulated compartments give 2.4 (A) and
#                2.2 (B) Nm at full supply, so the torque map never clips what the law asks.
name: planar_rtsbt_rig
description: Planar RTSBT (4.6) with gains and actuator for the pneumatic rig (HIL and sim alike).
duration_s: 80
control_rate_hz: 1000
plant_rate_hz: 1000           # chosen: as planar_rtsbt_exp (the emulator steps the plant at this rate too)
integrator: implicit_damping  # chosen: as planar_rtsbt_exp (B/M ~ 2e4 1/s)
law: rtsbt
gains: {lambda: 1.0, k_r: 1.0, k_J: 1.0}   # chosen k_J, see header
delay: {leader_to_follower_s: 0.04, follower_to_leader_s: 0.04}

leader:
  model: {preset: elbow2_exp, params: [0.2, 0.2, 0.003, 0.003]}   # Theta_r = [m_1, m_2, I_1, I_2]
  q0: [1.066, 1.01]              # chosen: tip at [0, 0.35], near the follower's
  K: 2
  theta0: [.nan, 0.05, 0.001, 0.001]
  robust: {gamma: 0.25, epsilon: 0.01}
  adaptive: {Gamma: 0.1}

follower:
  model:
    preset: planar3_exp
    params: [0.08, 0.08, 0.08, 0.75, 0.2]   # Theta_s = [m_1, m_2, m_3, k, d]
    options: {quadrature_order: 6}          # chosen (speed), as planar_rtsbt_exp
  q0: [0.0, 0.0, 0.0]            # chosen: a vented rig rests straight (the emulated one too, before the session)
  K: 0.1                         # chosen, see header
  theta0: [0.1, 0.1, 0.1, 0.8, 0.25]        # chosen, see header
  robust: {gamma: 0.1, epsilon: 1.0}        # derived gamma, chosen epsilon, see header
  adaptive: {Gamma: 0.1}
  limits: {tau_max: 2.0}                    # chosen, see header
  actuator: {time_constant_s: 0.08, dead_time_s: 0.02, rate_limit_per_s: 20}   # chosen, see header
  subtasks:
    # chosen q_rest: the straight arm (q0) is singular for motion along it (the y row of J is
    # zero), so a rest posture of q = 0 leaves the tip stuck until noise or the x coupling bends
    # it: on the rig that took up to 1.5 s, in sim none. This rest posture (the shape the arm
    # takes for the schedule's first targets) bends it in the free phase, on both plants.
    posture: {gain: 0.5, q_rest: [-0.3, 0.3, 0.3]}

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
