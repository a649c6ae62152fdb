# The dissertation's constant delays (Ch. 4.5): T_r = 0.3 s, T_s = 0.4 s, no loss, order kept.
# One file says how the link behaves: per topic class and direction the delay model (core/delay
# link profile, docs/delay.md) and the DDS QoS of the topic (transport's QoS format, docs/transport.md).
# T_r = leader -> follower, T_s = follower -> leader (dissertation names).
name: dissertation
seed: 1
topics:
  state:
    qos: {reliability: best_effort, durability: volatile, history: keep_last, depth: 4, deadline_ms: 50, liveliness: automatic, lease_ms: 1000}
    leader_to_follower: {delay_ms: 300}
    follower_to_leader: {delay_ms: 400}
  announce:
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1, deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}
    leader_to_follower: {delay_ms: 300}
    follower_to_leader: {delay_ms: 400}
  monitor:
    qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 16, deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}
    leader_to_follower: {delay_ms: 300}
    follower_to_leader: {delay_ms: 400}
  clock:            # teleop_clock's ping-pong: an ideal link, so the offset estimate sees the hosts, not the emulation
    qos: {reliability: best_effort, durability: volatile, history: keep_last, depth: 8, deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}
