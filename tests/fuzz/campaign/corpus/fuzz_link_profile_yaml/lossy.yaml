# Jittered, lossy link: 50 ms + uniform [0, 10] ms jitter (correlation 0.5) with 5 % iid loss one way,
# Gilbert-Elliott bursts, 2 % duplication and reordering the other way.
# One file says how the link behaves: per topic class and direction the delay model (core/delay
# link profile, docs/delay.md) and the DDS QoS of the topic (transport's QoS format, docs/transport.md).
# T_r = leader -> follower, T_s = follower -> leader (dissertation names).
name: lossy
seed: 1
topics:
  state:
    qos: {reliability: best_effort, durability: volatile, history: keep_last, depth: 4, deadline_ms: 50, liveliness: automatic, lease_ms: 1000}
    leader_to_follower: {delay_ms: 50, jitter: {kind: uniform, min_ms: 0, max_ms: 10, correlation: 0.5}, loss: {kind: iid, p: 0.05}}
    follower_to_leader: {delay_ms: 50, jitter: {kind: normal, sigma_ms: 3}, loss: {kind: gilbert_elliott, p_good_bad: 0.01, p_bad_good: 0.2, loss_good: 0.0, loss_bad: 0.5}, duplicate: {p: 0.02, gap_ms: 1}, reorder: true}
  announce:
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1, deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}
    leader_to_follower: {delay_ms: 0}
    follower_to_leader: {delay_ms: 0}
  monitor:
    qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 16, deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}
    leader_to_follower: {delay_ms: 50, jitter: {kind: uniform, min_ms: 0, max_ms: 10, correlation: 0.5}, loss: {kind: iid, p: 0.05}}
    follower_to_leader: {delay_ms: 50, jitter: {kind: normal, sigma_ms: 3}, loss: {kind: gilbert_elliott, p_good_bad: 0.01, p_bad_good: 0.2, loss_good: 0.0, loss_bad: 0.5}, duplicate: {p: 0.02, gap_ms: 1}, reorder: true}
  clock:            # teleop_clock's ping-pong: an ideal link, so the offset estimate sees the hosts, not the emulation
    qos: {reliability: best_effort, durability: volatile, history: keep_last, depth: 8, deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}
