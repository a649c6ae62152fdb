# Follower hardware bridge against the emulators (docs/bridge.md):
#   teleop_pneumatic_emulator --scenario sim/scenarios/planar_rtsbt_rig.yaml --link /tmp/teleop_pneumatic --natnet
serial:
  device: /tmp/teleop_pneumatic   # the real rig: /dev/ttyACM0 (Arduino Mega)
  baud: 115200
  pwm_hz: 100                     # 2.6.1.3
  watchdog_ms: 200                # the board vents after this much host silence
  pressure_limit_kpa: 145         # 20 psi supply = 137.9 kPa
  duty_limit: 1.0
  duty_slew_per_10ms: 0.1         # full swing in 100 ms
natnet:
  server: 127.0.0.1               # Motive's address
  local: 0.0.0.0
  multicast: false
  command_port: 1510
  data_port: 1511
calibration: calibration_emulated.yaml
estimator:
  kind: planar                    # 2.6.1.2: three labelled markers per segment
  # [backbone marker id, lateral marker id] per cluster, base first; id = model << 16 | marker
  clusters: [[65537, 65538], [65539, 65540], [65541, 65542], [65543, 65544]]
  lateral_side: 1
  # Hold the last estimate this long before the node holds (valves vent). 0.2 s, not 0.1: the
  # emulated rig shares a loaded 2-core host whose processes all stall ~100 ms now and then
  # (measured in the HIL runs, docs/hil.md), and venting on such a stall throws the session.
  # Still short against the arm's slowest time constant (beta / k = 0.27 s).
  hold_s: 0.2
  alpha: 0.5
  beta: 0.1
  # A curvature further than this from the tracker's prediction in one frame is no motion the arm
  # can make (a relabelled or swapped marker): rejected, and after hold_s of them the session ends
  # (docs/faults.md, "The hardware path"). 0 turns the gate off; 0.3 rad is the default.
  max_jump_rad: 0.3
  # The velocity's noise (for the monitors' measurement allowance, docs/monitor.md) is averaged
  # over this long; 1 s is the default.
  noise_window_s: 1.0
  # Between frames the estimate is carried to the control tick with its velocity, by at most this
  # long (0.025 s, three frames; 0: the law sees the frame-rate staircase).
  extrapolate_s: 0.025
command_rate_hz: 100
