# A spatial rig configured by Motive rigid-body names, with alignment and a bitstream request.
serial:
  device: /dev/ttyACM0
  baud: 115200
  pwm_hz: 100
  watchdog_ms: 200
  heartbeat_ms: 40
  pressure_limit_kpa: 145
  duty_limit: 0.9
  duty_slew_per_10ms: 0.1
natnet:
  server: 10.0.0.2
  local: 10.0.0.3
  multicast: false
  group: 239.255.42.99
  command_port: 1510
  data_port: 1511
  bitstream: "4.1"
calibration: calibration_emulated.yaml
estimator:
  kind: spatial
  rigid_body_names: [base, seg1, seg2, seg3]
  alignment: [[0, 0, 0, 1], [0, 0, 0.7071068, 0.7071068], [0, 0, 0, 1], [1, 0, 0, 0]]
  chart: bend_vector
  hold_s: 0.1
  alpha: 0.5
  beta: 0.1
command_rate_hz: 200
