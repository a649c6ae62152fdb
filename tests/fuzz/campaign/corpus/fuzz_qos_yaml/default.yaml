# The project's QoS profile: every policy of every topic class, set explicitly.
# Vendors' defaults differ (Fast DDS writers: RELIABLE + TRANSIENT_LOCAL, Cyclone: RELIABLE +
# VOLATILE), so nothing is left to them. Durations in milliseconds or "infinite".
# Must equal teleop::transport::default_qos_profile() (a unit test pins that).
qos:
  state:            # rt/teleop/{leader,follower}/state, TaskSpaceState at the control rate
    reliability: best_effort   # a late state is worse than a lost one; the playout buffer copes
    durability: volatile
    history: keep_last
    depth: 4                   # absorbs a burst between two listener wake-ups
    deadline_ms: 50            # 50 periods at 1 kHz: a stalled peer, not jitter
    liveliness: automatic
    lease_ms: 1000
  announce:         # rt/teleop/{leader,follower}/announce, SessionAnnounce
    reliability: reliable
    durability: transient_local  # a late-joining peer still sees the parameters
    history: keep_last
    depth: 1
    deadline_ms: infinite
    liveliness: automatic
    lease_ms: 2000
  monitor:          # rt/teleop/{leader,follower}/monitor, MonitorReport
    reliability: reliable
    durability: volatile
    history: keep_last
    depth: 16
    deadline_ms: infinite
    liveliness: automatic
    lease_ms: 2000
  clock_sync:       # rt/teleop/clock/{request,reply}, ClockSync
    reliability: best_effort   # a retransmitted probe would carry a wrong delay
    durability: volatile
    history: keep_last
    depth: 8
    deadline_ms: infinite
    liveliness: automatic
    lease_ms: 2000
  ping:             # rt/teleop/ping/{transport,raw}/{request,reply}, teleop_ping (--reliable overrides)
    reliability: best_effort
    durability: volatile
    history: keep_last
    depth: 16
    deadline_ms: infinite
    liveliness: automatic
    lease_ms: infinite
  command:          # rt/teleop/operator/command, OperatorCommand (teleop_dashboard --allow-input -> teleop_leader --input browser)
    reliability: reliable      # a lost release is resent, not left to the next heartbeat
    durability: volatile       # a late-joining leader must not act on an old command
    history: keep_last
    depth: 4                   # the leader takes the newest; older ones it rejects as stale anyway
    deadline_ms: infinite      # silence is the leader's own 0.1 s timeout (docs/input.md)
    liveliness: automatic
    lease_ms: 2000
