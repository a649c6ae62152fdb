# Every field of a link: section and a playout: section (docs/delay.md), for the fuzzer's seeds.
link:
  leader_to_follower:
    delay_s: 0.02
    jitter: {kind: pareto, scale_ms: 2, shape: 2.5, correlation: 0.3, clip_ms: 30}
    loss: {kind: gilbert_elliott, p_good_bad: 0.01, p_bad_good: 0.3, loss_good: 0.001, loss_bad: 0.6}
    duplicate: {p: 0.01, gap_s: 0.001}
    reorder: false
    bandwidth: {rate_kbit_per_s: 512, bucket_bytes: 3000, queue_limit_ms: 200}
    seed: 7
  follower_to_leader:
    trace: {file: trace.txt, loop: false}
    jitter: {kind: uniform, min_s: 0, max_s: 0.004}
    bandwidth: {rate_bytes_per_s: 100000}
playout:
  delay_ms: 40
  period_ms: 1
  bridge: extrapolate
  max_extrapolation_ms: 20
  gap_factor: 1.5
  interpolate: true
  discard_late: false
  delay_slew: 0.05
  capacity: 256
