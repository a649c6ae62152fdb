# Monitoring scenario (docs/monitoring_in_sim.md): the 4.5.2 setting (../spatial_rtsbt.yaml) with jitter, loss and playout.
# Everything as spatial_rtsbt.yaml except the link and monitor sections at the end.
name: spatial_rtsbt_jitter_playout
description: >
  spatial_rtsbt with jittered (normal, sigma 15 ms, clipped at 45 ms) and lossy (2 % iid) links
  whose delays stay below the bounds, behind playout buffers at the constant Tbar_i.
duration_s: 30
control_rate_hz: 1000
plant_rate_hz: 2000          # chosen: 2 plant steps per control tick (torque held: ZOH)
integrator: implicit_damping # chosen for speed; rk4 at 1-5 kHz gives free-phase errors within 1.5 mm of these
law: rtsbt
discretization: implicit     # the laws' damping and robust terms at the end of each period (docs/control.md, "Discrete time")
gains: {lambda: 1.4, k_r: 1.0, k_J: 0.1}
delay: {leader_to_follower_s: 0.3, follower_to_leader_s: 0.4}

leader:
  model:
    preset: elbow3_sim
    params: [1.0, 1.0]                    # true Theta_r = [m_2, m_3]
    options: {link_radius: 0.02}          # chosen: solid rods, keeps M_r > 0 (SEED_NOTES 2)
  q0: [-0.19634954084936207, 1.0471975511965976, 0.2617993877991494]   # [-pi/16, pi/3, pi/12]
  K: 2.5
  theta0: [0.5, 0.5]
  robust: {gamma: 1.0, epsilon: 0.01}
  disturbance_rejection: {eta: 0.1, varepsilon: 0.1}
  adaptive: {Gamma: 5.0}                  # used only with law: atsbt (4.5.1)

follower:
  model:
    preset: spatial2_sim_cv               # the bend-vector chart: no singularity at straight (docs/model.md)
    params: [1.0, 1.0, 0.4, 0.25]         # true Theta_s = [m_1, m_2, k, beta]
    options: {quadrature_order: 6}        # chosen: 6 Gauss points per segment (speed; errors unchanged vs 10)
  q0: [0.45344984105855446, -0.26179938779914935, 0.22672492052927723, 0.13089969389957468]   # (theta, phi) = (pi/6, -pi/6, pi/12, pi/6) in the bend-vector chart
  K: 2.5
  theta0: [1.25, 1.0, 0.5, 0.75]
  robust: {gamma: 1.0, epsilon: 0.01}
  disturbance_rejection: {eta: 2.0, varepsilon: 0.01, w0: [0, 0, 0]}
  adaptive: {Gamma: 5.0}
  subtasks:
    # chosen (SEED_NOTES 7): without it the follower drifts in its null space.
    posture: {gain: 0.5, q_rest: [0.5235987755982988, 0.0, 0.2617993877991494, 0.0]}
  disturbance: {preset: eq_4_24}

operator:
  stiffness: 350
  damping: 80
  force_max: 25
  schedule:
    - {start_s: 5, end_s: 15, target: [1.0, -1.0, -0.5]}
    - {start_s: 20, end_s: 30, target: [1.0, 1.0, -0.5]}
    - {start_s: 35, end_s: 45, target: [-0.75, 1.0, -0.5]}
    - {start_s: 50, end_s: 60, target: [-0.75, -1.0, -0.5]}
    - {start_s: 65, end_s: 75, target: [1.0, -1.0, 0.5]}

output: {log_rate_hz: 100, plots: true}

# The bounds stay delay{} above (Tbar_r = 0.3 s, Tbar_s = 0.4 s); the network does this:
link:
  leader_to_follower: {delay_ms: 250, jitter: {kind: normal, sigma_ms: 15, clip_ms: 45}, loss: {kind: iid, p: 0.02}}
  follower_to_leader: {delay_ms: 350, jitter: {kind: normal, sigma_ms: 15, clip_ms: 45}, loss: {kind: iid, p: 0.02}}
playout: {interpolate: true}   # constant Tbar_i per direction (the bounds above)

monitor:
  model: truth
  supervise: true
  bound: {with_forces: true}   # Cor. 4.1.2 with mu_h = force_max sqrt(3)
