# The monitors' labelled evaluation (teleop_monitor_eval; docs/monitor.md, "Evaluation").
# Every case runs from the scenario's own start and `starts` perturbed ones, unsupervised and
# supervised. kind nominal: the premises of Thm 4.1 hold (delays within their bounds, lambda
# Tbar < 1, gains in the sampled-stable range); kind fault: something named is broken. Whether
# a run failed is read from its trajectory (divergence below), not from its kind.
divergence: {tip_speed_m_s: 10.0, coordinate: 12.566, sync_error_m: 3.0}   # nominal: leader tip <= 5.5 m/s, follower <= 1.6 m/s
perturbation_rad: 0.01
transient_s: 1.0
after_divergence_s: 1.0
cases:
  # --- nominal -------------------------------------------------------------------------------
  - {name: spatial, scenario: ../spatial_rtsbt.yaml, kind: nominal, starts: 8}
  - name: spatial_nominal_model          # the storage's M from Theta^0, as a node has it
    scenario: ../spatial_rtsbt.yaml
    kind: nominal
    starts: 8
    set: ["monitor.model=nominal"]
  - {name: spatial_jitter_playout, scenario: ../monitoring/spatial_rtsbt_jitter_playout.yaml, kind: nominal, starts: 8,
     duration_s: 80}
  - name: spatial_loss_10pct
    scenario: ../spatial_rtsbt.yaml
    kind: nominal
    starts: 8
    set: ["link={leader_to_follower: {delay_ms: 300, loss: {kind: iid, p: 0.1}}, follower_to_leader: {delay_ms: 400, loss: {kind: iid, p: 0.1}}}"]
  - {name: spatial_avoid, scenario: ../spatial_rtsbt_avoid.yaml, kind: nominal, starts: 8}
  - {name: spatial_wall, scenario: ../spatial_rtsbt_wall.yaml, kind: nominal, starts: 8}
  - {name: spatial_atsbt_vs_rtsbt, scenario: ../spatial_atsbt_vs_rtsbt.yaml, kind: nominal, starts: 8}
  - {name: planar_rtsbt_exp, scenario: ../planar_rtsbt_exp.yaml, kind: nominal, starts: 8}
  - {name: planar_rtsbt_rig, scenario: ../planar_rtsbt_rig.yaml, kind: nominal, starts: 8}
  - {name: planar_atsbt_sim, scenario: ../planar_atsbt_sim.yaml, kind: nominal, starts: 8}
  # --- faults --------------------------------------------------------------------------------
  - name: delay_step_lambda12
    scenario: ../monitoring/spatial_rtsbt_delay_step.yaml
    kind: fault
    fault: "lambda 12 (lambda Tbar 8.4), delays stepped to 3 s at 8 s"
    duration_s: 60
    starts: 4
    set: ["gains.lambda=12",
          "link={leader_to_follower: {trace: {file: traces/step_300_to_3000ms.txt, loop: false}}, follower_to_leader: {trace: {file: traces/step_400_to_3000ms.txt, loop: false}}}"]
  - name: delay_step_3s
    scenario: ../monitoring/spatial_rtsbt_delay_step.yaml
    kind: fault
    fault: "delays stepped to 3 s at 8 s (lambda Tbar 0.98 -> 8.4)"
    fault_at_s: 8
    duration_s: 60
    starts: 4
    set: ["link={leader_to_follower: {trace: {file: traces/step_300_to_3000ms.txt, loop: false}}, follower_to_leader: {trace: {file: traces/step_400_to_3000ms.txt, loop: false}}}"]
  - {name: lambda_20, scenario: ../spatial_rtsbt.yaml, kind: fault, fault: "lambda 20 (lambda Tbar 14)", starts: 4,
     set: ["gains.lambda=20"]}
  - name: explicit_gain_25
    scenario: ../spatial_rtsbt.yaml
    kind: fault
    fault: "explicit law, follower K 25 (K dt / m_min 2.2)"
    starts: 4
    set: ["discretization=explicit", "follower.K=25"]
  - name: explicit_gain_21
    scenario: ../spatial_rtsbt.yaml
    kind: fault
    fault: "explicit law, follower K 21 (K dt / m_min 1.84)"
    starts: 4
    set: ["discretization=explicit", "follower.K=21"]
  - name: mocap_bias
    scenario: ../spatial_rtsbt.yaml
    kind: fault
    fault: "follower q biased by 0.3 rad per bend component from 10 s"
    fault_at_s: 10
    starts: 4
    set: ["follower.sensor_fault={bias: [0.3, 0.3, 0.3, 0.3], bias_at_s: 10}"]
  - name: mocap_frozen
    scenario: ../spatial_rtsbt.yaml
    kind: fault
    fault: "follower sensor frozen for 10 s from 22 s (q held, qdot 0)"
    fault_at_s: 22
    starts: 4
    set: ["follower.sensor_fault={freeze_at_s: 22, freeze_for_s: 10}"]
  - name: params_beyond_gamma
    scenario: ../spatial_rtsbt.yaml
    kind: fault
    fault: "follower truth Theta 4x Theta^0 (||Theta^0 - Theta|| >> gamma)"
    starts: 4
    set: ["follower.model.params=[5.0, 4.0, 2.0, 3.0]"]
  - name: gilbert_elliott
    scenario: ../spatial_rtsbt.yaml
    kind: fault
    fault: "Gilbert-Elliott bursts, mean 0.5 s, 20 % lost"
    starts: 4
    set: ["link={leader_to_follower: {delay_ms: 300, loss: {kind: gilbert_elliott, p_good_bad: 0.0005, p_bad_good: 0.002, loss_good: 0.0, loss_bad: 1.0}}, follower_to_leader: {delay_ms: 400, loss: {kind: gilbert_elliott, p_good_bad: 0.0005, p_bad_good: 0.002, loss_good: 0.0, loss_bad: 1.0}}}"]
  - name: stalled_leader
    scenario: ../spatial_rtsbt.yaml
    kind: fault
    fault: "leader's stream silent for 2 s at 20 s"
    fault_at_s: 20
    starts: 4
    set: ["link={leader_to_follower: {trace: {file: evaluation/traces/stall_2s_at_20s_300ms.txt, loop: false}}, follower_to_leader: {delay_ms: 400}}"]
