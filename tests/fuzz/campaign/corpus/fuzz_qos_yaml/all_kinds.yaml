# Every policy value of the QoS format (docs/transport.md).
qos:
  state:    {reliability: best_effort, durability: volatile, history: keep_last, depth: 4, deadline_ms: 50, liveliness: automatic, lease_ms: 1000}
  announce: {reliability: reliable, durability: transient_local, history: keep_all, depth: 1, deadline_ms: infinite, liveliness: manual_by_participant, lease_ms: 2000}
  monitor:  {reliability: reliable, durability: volatile, history: keep_last, depth: 16, deadline_ms: 0.5, liveliness: manual_by_topic, lease_ms: infinite}
