name: trace
description: a trace-driven direction and an ideal one
seed: 3
topics:
  state:
    qos: {reliability: best_effort, durability: volatile, history: keep_last, depth: 4, deadline_ms: 50, liveliness: automatic, lease_ms: 1000}
    leader_to_follower: {trace: trace.txt}
    follower_to_leader: {delay_ms: 30, jitter: {kind: none}, loss: {kind: none}}
  announce:
    qos: {reliability: reliable, durability: transient_local, history: keep_all, depth: 1, deadline_ms: infinite, liveliness: manual_by_topic, lease_ms: infinite}
