# Short constant delays for tests where the delay is not the point: 20 ms / 30 ms.
# One file says how the link behaves: per topic class and direction the delay model (core/delay
# link profile, docs/delay.md) and the DDS QoS of the topic (transport's QoS format, docs/transport.md).
# T_r = leader -> follower, T_s = follower -> leader (dissertation names).
name: short
seed: 1
topics:
  state:
    qos: {reliability: best_effort, durability: volatile, history: keep_last, depth: 4, deadline_ms: 50, liveliness: automatic, lease_ms: 1000}
    leader_to_follower: {delay_ms: 20}
    follower_to_leader: {delay_ms: 30}
  announce:
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1, deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}
    leader_to_follower: {delay_ms: 0}
    follower_to_leader: {delay_ms: 0}
  monitor:
    qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 16, deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}
    leader_to_follower: {delay_ms: 20}
    follower_to_leader: {delay_ms: 30}
  clock:            # teleop_clock's ping-pong: an ideal link, so the offset estimate sees the hosts, not the emulation
    qos: {reliability: best_effort, durability: volatile, history: keep_last, depth: 8, deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}
