name: spatial_rtsbt_delay_step
description: "spatial_rtsbt with both delays stepped at t = 8 s from 0.3/0.4 s to 1.5 s (far beyond the bounds Tbar_r = 0.3, Tbar_s = 0.4 the gains were chosen for: lambda (Tbar) = 0.98 -> 4.2). Run with --set monitor.supervise=true for the supervised variant.\n"
duration_s: 20
control_rate_hz: 1000
plant_rate_hz: 2000
integrator: implicit_damping
law: rtsbt
discretization: implicit
gains: {lambda: 1.4, k_r: 1.0, k_J: 0.1}
delay: {leader_to_follower_s: 0.3, follower_to_leader_s: 0.4}
leader:
  model:
    preset: elbow3_sim
    params: [1.0, 1.0]
    options: {link_radius: 0.02}
  q0: [-0.19634954084936207, 1.0471975511965976, 0.2617993877991494]
  K: 2.5
  theta0: [0.5, 0.5]
  robust: {gamma: 1.0, epsilon: 0.01}
  disturbance_rejection: {eta: 0.1, varepsilon: 0.1}
  adaptive: {Gamma: 5.0}
follower:
  model:
    preset: spatial2_sim_cv
    params: [1.0, 1.0, 0.4, 0.25]
    options: {quadrature_order: 6}
  q0: [0.45344984105855446, -0.26179938779914935, 0.22672492052927723, 0.13089969389957468]
  K: 2.5
  theta0: [1.25, 1.0, 0.5, 0.75]
  robust: {gamma: 1.0, epsilon: 0.01}
  disturbance_rejection: {eta: 2.0, varepsilon: 0.01, w0: [0, 0, 0]}
  adaptive: {Gamma: 5.0}
  subtasks:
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
link:
  leader_to_follower: {trace: {file: [traces/step_300_to_1500ms.txt], loop: false}}
  follower_to_leader: {trace: {file: traces/step_400_to_1500ms.txt, loop: false}}
monitor:
  model: truth
  supervise: false
  bound: {with_forces: true}