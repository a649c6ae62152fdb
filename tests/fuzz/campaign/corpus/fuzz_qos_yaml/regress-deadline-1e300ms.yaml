qos:
  state: {reliability: best_effort, durability: volatile, history: keep_last, depth: 4, deadline_ms: 50, liveliness: automatic, lease_ms: 1000}
  announce: {reliability: reliable, durability: transient_local, history: keep_all, depth: 1, deadline_ms: infinite, liveliness: manual_by_participant, lease_ms: 2000}
  monitor: {reliability: reliable, durability: volatile, history: keep_last, depth: 16, deadline_ms: 1.0000000000000001e+300, liveliness: manual_by_topic, lease_ms: infinite}