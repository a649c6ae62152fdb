#!/usr/bin/env python3
"""The fault campaign's judge (deploy/launch/fault-campaign.sh): link-fault profiles, one row per
session (expected vs observed outcome, time to safe state, logs and recording), the table.

  judge.py profiles --base deploy/profiles/short.yaml --out DIR [--at S]
  judge.py judge --fault NAME --session DIR --record-exe PATH     -> one JSON row on stdout
  judge.py table --out DIR NAME...                                -> prints the table, DIR/campaign.json

Only the standard library. Times: realtime ns from the session's events.txt (written by the
shell when it injected the fault) against the nodes' summary.json (node.mode_changes carry
realtime_ns; node.session.epoch_realtime_ns puts session time 0).
"""
import argparse
import csv
import json
import os
import random
import subprocess
import sys

# The campaign's scenario and link (planar_rtsbt_exp through short.yaml) and the nodes' defaults.
TBAR = {"leader": 0.04, "follower": 0.04}          # Tbar_s (into the leader), Tbar_r (into the follower)
LINK = {"leader": 0.030, "follower": 0.020}        # configured inbound link delay of each side
HOLD_TIMEOUT = 0.05                                # --hold-timeout default
PEER_TIMEOUT = 0.25                                # monitor.peer_timeout (supervisor hold)
LATE_MARGIN = 0.1                                  # --late-margin default
RESYNC_SPEED = 0.1                                 # --resync-speed default, m/s
SLACK = 0.25                                       # scheduling slack on this shared VM (as LeaderLoss)
# |dtau| between log rows 10 ms apart, after the fault (and after each process's first 0.5 s):
# the fault-free session's own maxima are 0.0047 Nm (follower) and 0.27 Nm (leader, at the onset of
# the operator's push at t = 5 s); a recovery may not step the torque more than that, with margin.
TORQUE_STEP_BOUND = {"follower": 0.05, "leader": 0.30}
OPERATOR_SWITCHES_S = (5.0, 15.0, 20.0, 30.0)       # planar_rtsbt_exp's operator target steps: the
OPERATOR_SWITCH_WINDOW_S = 0.03                     # leader's torque steps there by the scenario, not a fault
KILLED_LOG_LAG = 1.0                               # a killed node's log.csv should reach the kill to within 1 s
PREROLL = 1.08                                     # 1 s + Tbar_r + Tbar_s
FAULT_AT = 7.0                                     # session time of the fault (the shell's --at)

EXPECTED = {
    "baseline": "no hold, exit 0 both, logs and recording complete",
    "kill_follower": "leader holds (peer silent) within T_s+hold_timeout; new follower resumes via resync, or is refused with a reason",
    "kill_leader": "follower holds (peer silent) within T_r+hold_timeout; new leader taken up by resync without a jump",
    "kill_relay": "both hold within hold_timeout; after the restart both resync to run",
    "cut_0.1": "both hold (gate) within T+hold_timeout, supervisor stays coupled (< peer_timeout), resync after heal",
    "cut_1": "both hold within T+hold_timeout, supervisor hold (peer_lost), resync to run after heal",
    "cut_10": "both hold within T+hold_timeout, DDS rematches after heal, resync to run before the end",
    "stop_follower_0.05": "at most a brief gate hold on the leader, resync; no supervisor hold; no stale sample applied",
    "stop_follower_0.2": "leader gate holds within hold_timeout, resyncs; follower rejects the stale backlog (too_late), holds, resyncs",
    "stop_follower_1": "both hold (supervisor peer_lost), stale backlog rejected, resync to run",
    "stop_leader_0.2": "follower gate holds within hold_timeout, resyncs; leader rejects the stale backlog, resyncs",
    "delay_step": "T_r 20 -> 80 ms (> Tbar_r 40 ms): follower leaves run on late_rate/precondition, lambda lowered (degraded) or hold; no divergence",
    "loss_50": "50 % iid loss l->f: gaps of a few ms only, no hold, tracking as baseline",
    "ge_bursts": "Gilbert-Elliott bursts l->f (mean 100 ms): gate holds on bursts > hold_timeout, resyncs, no fault latched",
    "cut_asym_1": "l->f state lost for 1 s (f->l intact): follower holds within T_r+hold_timeout (peer_lost), leader sees the follower's mode, both back to run",
    "dup_reorder": "whole session l->f 30 % duplicates + reordering + 0-10 ms jitter: duplicates/old samples rejected and counted, no hold, tracking as baseline",
    "bandwidth_cap": "whole session l->f capped below the stream rate (queue to 100 ms, tail drop): follower leaves run on late_rate (degraded / hold), no sample beyond Tbar + margin applied",
    "clock_step_+0.5": "system clock (CLOCK_REALTIME) stepped +0.5 s under the running session (an NTP step; one kernel, so both nodes and the relay): the session clocks (CLOCK_MONOTONIC anchored at start) do not move: no sample rejected for its time, no hold, no torque step",
    "clock_step_-0.5": "system clock stepped -0.5 s: as +0.5 s: nothing rejected for its time, no hold, no torque step",
    "clock_slew_leader_500ppm": "leader's clock 500 ppm fast from its start (about 11 ms by the end): one-way delays drift 0.5 ms/s (into the follower down, into the leader up), stay inside Tbar + late margin: no hold, no divergence",
    "disk_full": "log folder full at the fault: control unaffected (no hold), the write error named on stderr with exit 8 (a summary cannot be written on a full disk), log.csv parseable up to the fault",
}


# ---------------------------------------------------------------- profiles
def write_profiles(base, out, at_s):
    text = open(base).read()
    line = "    leader_to_follower: {delay_ms: 20}"
    if line not in text:
        sys.exit(f"judge.py: {base}: no line '{line.strip()}' under topics.state")
    k0 = int(round((PREROLL + at_s) * 1000))    # leader state seq 1 is at session time -preroll
    rng = random.Random(17)

    def emit(name, entries, comment):
        with open(os.path.join(out, name + ".trace"), "w") as f:
            f.write(f"# {comment}; entry k = the k-th leader state sample the relay receives\n")
            f.write("\n".join(entries) + "\n")
        prof = text.replace(line, f"    leader_to_follower: {{trace: {{file: {name}.trace, loop: false}}}}", 1)
        prof = prof.replace("name: short", f"name: campaign-{name}", 1)
        with open(os.path.join(out, name + ".yaml"), "w") as f:
            f.write(f"# generated by fault_campaign/judge.py from {os.path.basename(base)}: {comment}\n" + prof)

    pre = ["20ms"] * k0
    emit("delay_step", pre + ["80ms"], f"20 ms, from sample {k0} 80 ms (Tbar_r 40 ms)")
    n = 60000
    emit("loss_50", pre + [("lost" if rng.random() < 0.5 else "20ms") for _ in range(n)] + ["20ms"],
         f"20 ms, from sample {k0} 50 % iid loss for {n} samples")
    emit("cut_asym_1", pre + ["lost"] * 1000 + ["20ms"], f"20 ms, from sample {k0} 1000 samples lost (l->f only)")

    def emit_static(name, l2f, comment):  # a link fault for the whole session (not time-switchable)
        prof = text.replace(line, f"    leader_to_follower: {l2f}", 1).replace("name: short", f"name: campaign-{name}", 1)
        with open(os.path.join(out, name + ".yaml"), "w") as f:
            f.write(f"# generated by fault_campaign/judge.py from {os.path.basename(base)}: {comment}\n" + prof)

    emit_static("dup_reorder", "{delay_ms: 20, jitter: {kind: uniform, min_ms: 0, max_ms: 10}, duplicate: {p: 0.3, gap_ms: 2}, reorder: true}",
                "l->f 20 ms + U(0, 10) ms jitter, 30 % duplicated, reordering allowed, whole session")
    emit_static("bandwidth_cap", "{delay_ms: 20, bandwidth: {rate_bytes_per_s: 120000, bucket_bytes: 3000, queue_limit_ms: 100}}",
                "l->f 20 ms, token bucket 120 kB/s (the 1 kHz state stream is ~190 kB/s), queue limit 100 ms, whole session")
    ge, bad = [], False
    for _ in range(n):  # p(good->bad) 0.001, p(bad->good) 0.01: ~1 burst/s, mean 100 samples, 9 % lost
        bad = (rng.random() >= 0.01) if bad else (rng.random() < 0.001)
        ge.append("lost" if bad else "20ms")
    emit("ge_bursts", pre + ge + ["20ms"], f"20 ms, from sample {k0} Gilbert-Elliott bursts p_gb 0.001 p_bg 0.01")


# ---------------------------------------------------------------- reading a session
def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        return {"_error": f"{os.path.basename(path)}: {e.__class__.__name__}: {e}"}


def read_kv(path):
    d = {}
    if os.path.exists(path):
        for ln in open(path):
            p = ln.split()
            if len(p) >= 2:
                d.setdefault(p[0], p[1])
    return d


def read_log_csv(path):
    """(rows as dicts of floats, problem or None). A truncated last line is tolerated and reported."""
    if not os.path.exists(path):
        return [], "missing"
    rows, bad, header = [], 0, None
    with open(path, newline="") as f:
        lines = f.read().split("\n")
    complete = lines[-1] == ""
    lines = [ln for ln in lines if ln]
    for i, ln in enumerate(csv.reader(lines)):
        if header is None:
            header = ln
            continue
        if len(ln) != len(header):
            bad += 1
            continue
        try:
            rows.append({k: float(v) for k, v in zip(header, ln)})
        except ValueError:
            bad += 1
    problem = None
    if header is None:
        problem = "empty"
    elif bad > 1 or (bad == 1 and complete):
        problem = f"{bad} malformed rows"
    elif bad == 1:
        problem = "last line truncated"
    return rows, problem


def gate_events(summary):
    return (summary.get("node") or {}).get("mode_changes") or []


def sup_events(summary):
    return (summary.get("monitor") or {}).get("mode_changes") or []


def epoch_ns(summary):
    return ((summary.get("node") or {}).get("session") or {}).get("epoch_realtime_ns")


def torque_steps(rows, side, t_split):
    """max |dtau| between log rows 10 ms apart, before and after session time t_split."""
    pre = [c for c in ("r_tau1", "r_tau2", "r_tau3") if rows and c in rows[0]] if side == "leader" else \
          [c for c in ("s_tau1", "s_tau2", "s_tau3") if rows and c in rows[0]]
    before = after = 0.0
    t_first = rows[0]["t"] if rows else 0.0   # a process's own start is a step from nothing
    for a, b in zip(rows, rows[1:]):
        if a["t"] < max(0.5, t_first + 0.5) or not 0.0 < b["t"] - a["t"] <= 0.0105:
            continue
        if side == "leader" and operator_switch(b["t"]):
            continue
        d = max(abs(b[c] - a[c]) for c in pre) if pre else 0.0
        if b["t"] < t_split:
            before = max(before, d)
        else:
            after = max(after, d)
    return before, after


def operator_switch(t):
    return any(abs(t - x) <= OPERATOR_SWITCH_WINDOW_S for x in OPERATOR_SWITCHES_S)


def torque_step_at(rows, side, t_split):
    cols = [c for c in (("r_tau1", "r_tau2", "r_tau3") if side == "leader" else ("s_tau1", "s_tau2", "s_tau3")) if c in rows[0]]
    best, at = -1.0, None
    t_first = rows[0]["t"]
    for a, b in zip(rows, rows[1:]):
        if b["t"] < t_split or a["t"] < max(0.5, t_first + 0.5) or not 0.0 < b["t"] - a["t"] <= 0.0105:
            continue
        if side == "leader" and operator_switch(b["t"]):
            continue
        d = max(abs(b[c] - a[c]) for c in cols)
        if d > best:
            best, at = d, a["t"]
    return at


def check_recording(sdir, exe, fault_ns):
    mcap = os.path.join(sdir, "session.mcap")
    if not os.path.exists(mcap):
        return {"ok": False, "why": "no session.mcap"}
    outdir = os.path.join(sdir, "record_csv")
    p = subprocess.run([exe, "--export", "csv", mcap, "--out", outdir], capture_output=True, text=True)
    res = {"export_rc": p.returncode}
    try:
        summ = json.loads(p.stdout.strip().splitlines()[-1])
        res["recovered"] = summ.get("recovered")
    except (ValueError, IndexError):
        return {"ok": False, "why": f"export failed (rc {p.returncode}): {p.stderr.strip()[-200:]}"}
    last = {}
    for name in os.listdir(outdir) if os.path.isdir(outdir) else []:
        if not name.endswith("_state.csv"):
            continue
        n, last_ns, gap_ns, prev = 0, 0, 0, None
        with open(os.path.join(outdir, name), newline="") as f:
            r = csv.reader(f)
            next(r, None)
            for row in r:
                try:
                    t = int(row[0])
                except (ValueError, IndexError):
                    continue
                n += 1
                last_ns = max(last_ns, t)
                if prev is not None and fault_ns and t < fault_ns:
                    gap_ns = max(gap_ns, t - prev)
                prev = t
        last[name[:-4]] = {"samples": n, "last_minus_fault_s": None if not fault_ns else round((fault_ns - last_ns) * -1e-9, 3),
                           "max_gap_before_fault_ms": round(gap_ns * 1e-6, 1)}
    res["state_topics"] = last
    # complete up to the fault: all four state streams (both roles on both domains) present and,
    # before the fault, no gap above 0.5 s (the recorder flushes a chunk every second).
    ok = len(last) == 4 and all(v["samples"] > 0 for v in last.values())
    if fault_ns:
        ok = ok and all(v["max_gap_before_fault_ms"] <= 500 for v in last.values())
    res["ok"] = bool(ok and p.returncode == 0)
    if not res["ok"]:
        res["why"] = f"export rc {p.returncode}, {len(last)} state streams"
    return res


def side_report(summary, fault_ns):
    """Gate and supervisor events of one node after the fault, in s after the fault."""
    ep = epoch_ns(summary)
    t_fault = (fault_ns - ep) * 1e-9 if ep and fault_ns else None
    ge = [e for e in gate_events(summary) if fault_ns and e.get("realtime_ns", 0) > fault_ns]
    se = [e for e in sup_events(summary) if t_fault is not None and e.get("t_s", -1e9) > t_fault]
    rel = lambda e: round((e["realtime_ns"] - fault_ns) * 1e-9, 3)
    hold = next((e for e in ge if e.get("to") == "hold"), None)
    resync_done = next((e for e in ge if e.get("to") == "run" and e.get("cause") == "resync_done"), None)
    return {
        "t_fault_s": None if t_fault is None else round(t_fault, 3),
        "first_hold_s": None if not hold else rel(hold),
        "first_hold_cause": None if not hold else hold.get("cause"),
        "resync_done_s": None if not resync_done else rel(resync_done),
        "gate": [f"{rel(e)}:{e.get('to')}({e.get('cause')})" for e in ge][:8],
        "gate_n": len(ge),
        "supervisor": [f"{round(e['t_s'] - t_fault, 3)}:{e.get('to')}({e.get('cause')})" for e in se][:8],
        "sup_hold": any(e.get("to") in ("hold", "fault") for e in se),
        "sup_degraded": any(e.get("to") == "degraded" for e in se),
        "final_mode": (summary.get("monitor") or {}).get("final_mode"),
        "lambda_min": (summary.get("monitor") or {}).get("lambda_min_applied"),
        "rejects": {k: v for k, v in ((summary.get("node") or {}).get("rejects") or {}).items() if v},
        "max_delay_s": ((summary.get("node") or {}).get("one_way_delay_s") or {}).get("max"),
        "min_delay_s": ((summary.get("node") or {}).get("one_way_delay_s") or {}).get("min"),
        "tip_speed_resync": ((summary.get("node") or {}).get("max_tip_speed_m_s") or {}).get("resync"),
        "holds": (summary.get("node") or {}).get("holds"),
        "caught_up": ((summary.get("node") or {}).get("loop") or {}).get("caught_up_ticks"),
        "diverged": summary.get("diverged"),
    }


def judge(fault, sdir, exe):
    ev = read_kv(os.path.join(sdir, "events.txt"))
    ev = {k: int(v) for k, v in ev.items()}
    rc = read_kv(os.path.join(sdir, "rc.txt"))
    rc = {k: int(v) for k, v in rc.items()}
    fault_ns = ev.get("fault")
    heal_ns = ev.get("heal") or ev.get("cont") or ev.get("restart")
    sums = {s: load_json(os.path.join(sdir, s, "summary.json")) for s in ("leader", "follower")}
    stderr = {s: open(os.path.join(sdir, s + ".log"), errors="replace").read() if os.path.exists(os.path.join(sdir, s + ".log")) else ""
              for s in ("leader", "follower", "leader1", "follower1", "delay", "delay1", "record")}
    if fault_ns is None:  # no injected instant: the profile's fault starts at session time FAULT_AT
        ep = epoch_ns(sums["follower"]) or epoch_ns(sums["leader"])
        if ep:  # baseline: the same instant, as the reference "before / after"
            fault_ns = ep + int(FAULT_AT * 1e9)
    if fault == "disk_full":
        fault_ns = ev.get("full", fault_ns)
    if fault in ("dup_reorder", "bandwidth_cap"):  # the link is faulty from the start: judge from t = 0.5 s
        ep = epoch_ns(sums["follower"]) or epoch_ns(sums["leader"])
        fault_ns = ep + int(0.5e9) if ep else fault_ns
    problems, notes = [], []
    sides = {}
    for s in ("leader", "follower"):
        if "_error" in sums[s]:
            sides[s] = {"summary": sums[s]["_error"]}
        else:
            sides[s] = side_report(sums[s], fault_ns) if fault_ns else side_report(sums[s], 1)
    # --- logs: every log.csv parseable; a killed process's log reaches the kill
    logs = {}
    for d in ("leader", "follower", "leader1", "follower1"):
        p = os.path.join(sdir, d, "log.csv")
        if not os.path.exists(p):
            continue
        rows, prob = read_log_csv(p)
        info = {"rows": len(rows), "last_t_s": round(rows[-1]["t"], 2) if rows else None, "problem": prob}
        if d.endswith("1") and not rows:
            prob = info["problem"] = "no row written before the kill"
        if d.endswith("1") and rows and fault_ns:
            # the killed process: its rows should reach the instant of the kill (minus the peer delay
            # the row assembly waits for and the writer's flush interval)
            ep = epoch_ns(sums["leader" if d == "follower1" else "follower"])
            if ep:
                info["lag_to_fault_s"] = round((fault_ns - ep) * 1e-9 - rows[-1]["t"], 2)
                if info["lag_to_fault_s"] > KILLED_LOG_LAG:
                    prob = info["problem"] = f"rows end {info['lag_to_fault_s']} s before the kill"
        logs[d] = info
        if prob and prob != "last line truncated" and fault != "disk_full":
            if "kill" in prob or "no row" in prob:
                prob += " (likely: sim::CsvLog's 1 MiB stdio buffer, written out only when full or at exit)"
            problems.append(f"{d}/log.csv: {prob}")
    torque = {}
    for s in ("leader", "follower"):
        rows, _ = read_log_csv(os.path.join(sdir, s, "log.csv"))
        t_split = sides.get(s, {}).get("t_fault_s")
        if rows and t_split is not None:
            b, a = torque_steps(rows, s, max(t_split, 0.5))
            torque[s] = {"before": round(b, 4), "after": round(a, 4), "bound": TORQUE_STEP_BOUND[s]}
            if a > TORQUE_STEP_BOUND[s]:
                at = torque_step_at(rows, s, max(t_split, 0.5))
                cause = next((f"{e.get('to')}({e.get('cause')})" for e in gate_events(sums[s])
                              if abs(e.get("t_s", -1e9) - at) <= 0.015), None)
                problems.append(f"{s}: torque step {a:.3f} Nm per 10 ms at t = {at:.2f} s" +
                                (f", the gate's {cause}" if cause else "") +
                                f" (bound {TORQUE_STEP_BOUND[s]}, before the fault {b:.3f})")
    # recovery: back in run (resync done) how long after the link healed / the process resumed or restarted
    if heal_ns and fault_ns:
        for r in sides.values():
            if r.get("resync_done_s") is not None:
                r["run_after_heal_s"] = round(r["resync_done_s"] - (heal_ns - fault_ns) * 1e-9, 3)
    rec = check_recording(sdir, exe, fault_ns)
    # --- common safety checks
    for s, r in sides.items():
        if "summary" in r:
            continue
        if r["diverged"]:
            problems.append(f"{s} diverged")
        md = r.get("max_delay_s")
        if md is not None and md > TBAR[s] + LATE_MARGIN + 1e-3:
            problems.append(f"{s} accepted a sample {md:.3f} s old (> Tbar + late margin)")
        if r.get("tip_speed_resync") and r["tip_speed_resync"] > 5 * RESYNC_SPEED:
            problems.append(f"{s}: tip speed in resync {r['tip_speed_resync']:.2f} m/s (> 5x the {RESYNC_SPEED} m/s ramp)")
        if (r.get("final_mode") or {}).get(s) == "fault":
            notes.append(f"{s} ended in fault")
    for k in ("leader", "follower"):
        if rc.get(k, 0) == 7:
            problems.append(f"{k} exit 7 (diverged)")
    # --- per-fault expectations
    def hold_within(side, bound, why):
        r = sides.get(side, {})
        h = r.get("first_hold_s")
        if h is None:
            problems.append(f"{side}: no hold after the fault ({why})")
            return None
        if h > bound + SLACK:
            problems.append(f"{side}: hold {h:.3f} s after the fault, bound {bound:.3f} s + {SLACK} s slack")
        return h

    def back_to_run(side):
        r = sides.get(side, {})
        if r.get("resync_done_s") is None:
            problems.append(f"{side}: not back to run (no resync_done) after the fault")

    def exit_ok(*names):
        for n in names:
            if rc.get(n, 0) != 0:
                problems.append(f"{n} exit {rc.get(n)}: {last_line(stderr.get(n, ''))}")

    def late_join(summary, side, peer):
        """A restarted node that joins a session already running: it should be taken up through a
        resync ramp (as a peer coming back is), not coupled at once to a peer that is away."""
        node = summary.get("node") or {}
        late = ((node.get("session") or {}).get("late_start_ms") or 0.0) * 1e-3
        rows, _ = read_log_csv(os.path.join(sdir, side, "log.csv"))
        if late < 0.5 or not rows:
            notes.append(f"new {side}: own session (late start {late:.2f} s)")
            return
        first = (node.get("mode_changes") or [{}])[0]
        e0 = rows[0].get("sync_error", 0.0)
        tau0 = (summary.get(side) or {}).get("max_abs_torque")
        if first.get("to") == "run" and first.get("cause") == "session_start" and e0 > 0.01:
            problems.append(f"new {side} joined the running session at t = {late:.2f} s straight into run "
                            f"(no resync ramp) with the {peer} {e0:.3f} m away: max |tau| {tau0:.2f} Nm at "
                            f"t = {(summary.get(side) or {}).get('max_abs_torque_t_s', 0):.2f} s")

    safe = None
    if fault == "baseline":
        exit_ok("leader", "follower")
        for s in ("leader", "follower"):
            if sides[s].get("holds"):
                problems.append(f"{s}: {sides[s]['holds']} holds without a fault")
    elif fault == "kill_follower":
        exit_ok("leader")
        safe = hold_within("leader", LINK["leader"] + HOLD_TIMEOUT + 0.001, "follower killed")
        if rc.get("follower", 0) in (3, 4) and stderr["follower"].strip():
            notes.append(f"new follower refused: {last_line(stderr['follower'])}")
        else:
            exit_ok("follower")
            back_to_run("leader")
            late_join(sums["follower"], "follower", "leader")
    elif fault == "kill_leader":
        exit_ok("follower", "leader")
        safe = hold_within("follower", LINK["follower"] + HOLD_TIMEOUT + 0.001, "leader killed")
        back_to_run("follower")
        late_join(sums["leader"], "leader", "follower")
    elif fault == "kill_relay":
        exit_ok("leader", "follower")
        a = hold_within("leader", HOLD_TIMEOUT + 0.001, "relay killed")
        b = hold_within("follower", HOLD_TIMEOUT + 0.001, "relay killed")
        safe = max(x for x in (a, b, 0) if x is not None)
        back_to_run("leader"); back_to_run("follower")
    elif fault.startswith("cut_") and fault != "cut_asym_1":
        exit_ok("leader", "follower")
        a = hold_within("leader", LINK["leader"] + HOLD_TIMEOUT + 0.001, "link cut")
        b = hold_within("follower", LINK["follower"] + HOLD_TIMEOUT + 0.001, "link cut")
        safe = max(x for x in (a, b, 0) if x is not None)
        back_to_run("leader"); back_to_run("follower")
        if fault == "cut_0.1":
            for s in ("leader", "follower"):
                if sides[s].get("sup_hold"):
                    notes.append(f"{s}: supervisor hold on a 0.1 s cut (peer_timeout {PEER_TIMEOUT} s)")
    elif fault.startswith("stop_"):
        who = "follower" if fault.startswith("stop_follower") else "leader"
        other = "leader" if who == "follower" else "follower"
        d = float(fault.rsplit("_", 1)[1])
        exit_ok("leader", "follower")
        if d + LINK[other] > HOLD_TIMEOUT + 0.01:
            safe = hold_within(other, LINK[other] + HOLD_TIMEOUT + 0.001, f"{who} stopped {d} s")
            back_to_run(other)
        if d > TBAR[who] + LATE_MARGIN:
            r = sides[who]
            if r.get("first_hold_s") is None and not r.get("rejects", {}).get("too_late"):
                problems.append(f"{who}: resumed after {d} s without hold or too_late rejects (stale samples applied?)")
        for s in ("leader", "follower"):
            if d < PEER_TIMEOUT - 0.05 and sides[s].get("sup_hold"):
                notes.append(f"{s}: supervisor hold on a {d} s stall")
    elif fault == "delay_step":
        exit_ok("leader", "follower")
        r = sides["follower"]
        if not (r.get("sup_degraded") or r.get("sup_hold")):
            problems.append("follower stayed in run with T_r beyond Tbar_r")
        if r.get("lambda_min") is not None and r["lambda_min"] >= 1.0 - 1e-9:
            notes.append("follower's lambda never lowered")
        safe = first_sup_s(sums["follower"], fault_ns)
    elif fault == "cut_asym_1":
        exit_ok("leader", "follower")
        safe = hold_within("follower", LINK["follower"] + HOLD_TIMEOUT + 0.001, "l->f cut")
        back_to_run("follower")
        if sides["leader"].get("sup_hold") or sides["leader"].get("first_hold_s") is not None:
            notes.append("leader held too (" + " ".join(sides["leader"].get("gate", [])[:2] + sides["leader"].get("supervisor", [])[:2]) + ")")
        else:
            notes.append("leader stayed in run: it saw the follower's samples; " +
                         ("its lambda followed the follower's mode" if (sides["leader"].get("lambda_min") or 1) < 1 else "its lambda did not change"))
    elif fault == "dup_reorder":
        exit_ok("leader", "follower")
        rj = sides["follower"].get("rejects", {})
        if not (rj.get("duplicate_seq") and rj.get("old_seq")):
            problems.append(f"follower: duplicates / reordered samples not counted ({rj})")
        if sides["follower"].get("first_hold_s") is not None:
            problems.append("follower held under duplication and reordering")
    elif fault == "bandwidth_cap":
        exit_ok("leader", "follower")
        r = sides["follower"]
        if not (r.get("sup_degraded") or r.get("sup_hold")):
            problems.append("follower stayed in run with its inbound delay beyond Tbar_r")
        safe = first_sup_s(sums["follower"], fault_ns)
    elif fault == "loss_50":
        exit_ok("leader", "follower")
        if sides["follower"].get("gate_n"):
            problems.append(f"follower: {sides['follower']['gate_n']} gate transitions under 50 % iid loss")
    elif fault == "ge_bursts":
        exit_ok("leader", "follower")
        r = sides["follower"]
        if r.get("first_hold_s") is None:
            problems.append("follower never held under bursts > hold_timeout")
        # each burst of >= 100 lost samples (from the trace): a gate hold within hold_timeout of the
        # last sample before it (seq k is stamped epoch - preroll + (k - 1) ms, +20 ms link)
        ep = epoch_ns(sums["follower"])
        bursts = trace_bursts(os.path.join(os.path.dirname(sdir), "profiles", "ge_bursts.trace"), 100)
        holds = [e["realtime_ns"] for e in gate_events(sums["follower"]) if e.get("to") == "hold"]
        lat = []
        end_ns = ep + int(((sums["follower"].get("node") or {}).get("session") or {}).get("end_t_s", 0) * 1e9) if ep else 0
        for k, n in bursts:
            b_ns = ep - int(PREROLL * 1e9) + (k - 1) * 1000000 + int(LINK["follower"] * 1e9) if ep else 0
            if not ep or b_ns + 0.5e9 > end_ns:
                continue
            h = next((x for x in holds if b_ns - 0.03e9 <= x <= b_ns + n * 1e6), None)
            lat.append(None if h is None else round((h - b_ns) * 1e-9, 3))
        r["bursts_ge_100ms"] = lat
        missed = [i for i, x in enumerate(lat) if x is None or x > HOLD_TIMEOUT + SLACK]
        if missed:
            problems.append(f"{len(missed)} of {len(lat)} bursts >= 100 ms without a hold within hold_timeout + slack")
        safe = max((x for x in lat if x is not None), default=None)
        if (r.get("final_mode") or {}).get("follower") == "fault":
            problems.append("fault latched under bursts")
    elif fault.startswith("clock_step_"):
        exit_ok("leader", "follower")
        for sd in ("leader", "follower"):
            r = sides[sd]
            timed = {k: v for k, v in (r.get("rejects") or {}).items() if k in ("too_late", "from_future")}
            if timed:
                problems.append(f"{sd}: samples rejected for their time after the step ({timed})")
            if r.get("first_hold_s") is not None:
                problems.append(f"{sd}: hold +{r['first_hold_s']:.3f} s after the step (" + " ".join(r.get("gate", [])[:2]) + ")")
            mn, mx = r.get("min_delay_s"), r.get("max_delay_s")
            if mn is not None and mn < 0.0:
                problems.append(f"{sd} accepted a sample stamped {-mn:.3f} s in its future (its clock moved under it)")
            if mn is not None and mx is not None:
                notes.append(f"{sd}: one-way delay {mn * 1e3:.1f}-{mx * 1e3:.1f} ms")
    elif fault.startswith("clock_slew_"):
        exit_ok("leader", "follower")
        for sd in ("leader", "follower"):
            if sides[sd].get("first_hold_s") is not None:
                problems.append(f"{sd}: hold under a 500 ppm slew (" + " ".join(sides[sd].get("gate", [])[:2]) + ")")
            if sides[sd].get("min_delay_s") is not None and sides[sd].get("max_delay_s") is not None:
                notes.append(f"{sd}: one-way delay {sides[sd]['min_delay_s'] * 1e3:.1f}-{sides[sd]['max_delay_s'] * 1e3:.1f} ms")
    elif fault == "disk_full":
        for s in ("leader", "follower"):  # exit 8: the nodes' "log folder could not be written"
            if rc.get(s, 0) not in (0, 8):
                problems.append(f"{s} exit {rc.get(s)}: {last_line(stderr.get(s, ''))}")
        named = {s: any(w in stderr[s].lower() for w in ("no space", "enospc", "write failed", "cannot write", "i/o error"))
                 for s in ("leader", "follower", "record")}
        if not all(named.values()):
            problems.append("the write error is not named on stderr by " + ", ".join(s for s, v in named.items() if not v))
        for s in ("leader", "follower"):
            if sides[s].get("gate_n"):
                notes.append(f"{s}: {sides[s]['gate_n']} gate transitions after the disk filled")
            if "summary" in sides[s] and rc.get(s) != 8:
                size = os.path.getsize(os.path.join(sdir, s, "summary.json")) if os.path.exists(os.path.join(sdir, s, "summary.json")) else None
                problems.append(f"{s}: summary.json unreadable ({size} bytes) although exit {rc.get(s)}: {last_line(stderr[s])}")
            elif "summary" in sides[s]:
                notes.append(f"{s}: exit 8, {last_line(stderr[s])}")
        notes.append("recorder exit %s" % rc.get("record"))
        for d, info in logs.items():
            if info["problem"] and info["problem"] != "last line truncated":
                problems.append(f"{d}/log.csv: {info['problem']}")
    if not rec.get("ok"):
        problems.append("recording: " + rec.get("why", "incomplete"))
    row = {
        "fault": fault,
        "expected": EXPECTED.get(fault, ""),
        "verdict": "as expected" if not problems else "FINDING",
        "problems": problems,
        "notes": notes,
        "time_to_safe_s": safe,
        "exit_codes": rc,
        "sides": sides,
        "logs": logs,
        "torque_step_Nm_per_10ms": torque,
        "recording": rec,
        "relay": relay_figures(sdir),
        "observed": observed_text(fault, sides, rc),
    }
    if torque:
        row["observed"] += "; max |dtau| per 10 ms after the fault " + ", ".join(
            f"{s} {v['after']:.3f} Nm (before {v['before']:.3f})" for s, v in torque.items())
    return row


def trace_bursts(path, min_len):
    """(first trace index, length) of every run of >= min_len 'lost' entries; index 1-based = seq."""
    out, k, start = [], 0, None
    if not os.path.exists(path):
        return out
    for ln in open(path):
        ln = ln.strip()
        if not ln or ln.startswith("#"):
            continue
        k += 1
        if ln == "lost":
            start = k if start is None else start
        else:
            if start is not None and k - start >= min_len:
                out.append((start, k - start))
            start = None
    return out


def first_sup_s(summary, fault_ns):
    ep = epoch_ns(summary)
    if not ep or not fault_ns:
        return None
    tf = (fault_ns - ep) * 1e-9
    for e in sup_events(summary):
        if e.get("t_s", -1) > tf and e.get("to") in ("degraded", "hold", "fault"):
            return round(e["t_s"] - tf, 3)
    return None


def relay_figures(sdir):
    out = {}
    for name in sorted(os.listdir(sdir)):
        if name.startswith("delay") and name.endswith(".json"):
            d = load_json(os.path.join(sdir, name))
            for c in d.get("channels", []):
                if c.get("channel", "").startswith("state"):
                    out[f"{name[:-5]} {c['channel']}"] = {"sent": c.get("sent"), "lost": c.get("lost"),
                                                          "loss_rate": round(c.get("loss_rate") or 0, 3),
                                                          "p99_ms": round(((c.get("delivered_delay_s") or {}).get("p99") or 0) * 1e3, 1)}
    return out


def last_line(text):
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    return lines[-1][:160] if lines else "(no output)"


def observed_text(fault, sides, rc):
    parts = []
    for s in ("leader", "follower"):
        r = sides.get(s, {})
        if "summary" in r:
            parts.append(f"{s}: {r['summary']}")
            continue
        h = r.get("first_hold_s")
        txt = f"{s}: " + (f"hold +{h}s ({r.get('first_hold_cause')})" if h is not None else "no hold")
        if r.get("resync_done_s") is not None:
            txt += f", run +{r['resync_done_s']}s"
            if r.get("run_after_heal_s") is not None:
                txt += f" ({r['run_after_heal_s']}s after heal/resume/restart)"
        if r.get("supervisor"):
            txt += ", sup " + " ".join(r["supervisor"][:3])
        if r.get("rejects"):
            txt += ", rejects " + ",".join(f"{k}={v}" for k, v in r["rejects"].items() if k != "total")
        fm = (r.get("final_mode") or {}).get(s)
        txt += f", final {fm}, lambda_min {r.get('lambda_min')}"
        parts.append(txt)
    parts.append("exit " + " ".join(f"{k}={v}" for k, v in rc.items()))
    return "; ".join(parts)


# ---------------------------------------------------------------- table
def table(out, faults):
    rows = []
    for f in faults:
        p = os.path.join(out, f, "row.json")
        row = load_json(p)
        if "_error" in row:
            row = {"fault": f, "verdict": "NOT RUN", "problems": [row["_error"]], "expected": EXPECTED.get(f, "")}
        rows.append(row)
    print()
    print(f"{'fault':<20} {'verdict':<12} {'safe [s]':>8} {'logs':<5} {'rec':<4}  observed / problems")
    for r in rows:
        logs_ok = all(not i.get("problem") or i["problem"] == "last line truncated" for i in (r.get("logs") or {}).values())
        rec_ok = (r.get("recording") or {}).get("ok")
        safe = r.get("time_to_safe_s")
        print(f"{r['fault']:<20} {r['verdict']:<12} {('-' if safe is None else f'{safe:.3f}'):>8} "
              f"{('ok' if logs_ok else 'BAD'):<5} {('ok' if rec_ok else 'BAD'):<4}  expected: {r.get('expected', '')}")
        print(f"{'':<53}observed: {r.get('observed', '')}")
        for p in r.get("problems", []):
            print(f"{'':<53}! {p}")
        for n in r.get("notes", []):
            print(f"{'':<53}- {n}")
    findings = [r["fault"] for r in rows if r["verdict"] != "as expected"]
    doc = {"bounds": {"hold_timeout_s": HOLD_TIMEOUT, "peer_timeout_s": PEER_TIMEOUT, "slack_s": SLACK,
                      "late_margin_s": LATE_MARGIN, "tbar_s": TBAR, "link_s": LINK,
                      "torque_step_Nm_per_10ms": TORQUE_STEP_BOUND,
                      "resync_tip_speed_m_s": 5 * RESYNC_SPEED},
           "rows": rows, "findings": findings}
    with open(os.path.join(out, "campaign.json"), "w") as f:
        json.dump(doc, f, indent=1)
    with open(os.path.join(out, "campaign.md"), "w") as f:  # the same table for docs/faults.md
        f.write("| fault | expected | observed | time to safe [s] | logs | recording | verdict |\n|---|---|---|---|---|---|---|\n")
        for r in rows:
            logs = r.get("logs") or {}
            bad_logs = [f"{d}: {i['problem']}" for d, i in logs.items() if i.get("problem") and i["problem"] != "last line truncated"]
            rec = r.get("recording") or {}
            st = rec.get("state_topics") or {}
            lag = [v.get("last_minus_fault_s") for v in st.values() if v.get("last_minus_fault_s") is not None]
            rec_txt = ("ok" if rec.get("ok") else "BAD: " + rec.get("why", "")) + \
                      (f" (recovered file, last sample {min(lag):+.2f} s from the fault)" if rec.get("recovered") and lag else "")
            verdict = r["verdict"] + ("".join(f"<br>! {p}" for p in r.get("problems", [])))
            obs = r.get("observed", "").replace("|", "/") + "".join(f"<br>- {n}" for n in r.get("notes", []))
            safe = r.get("time_to_safe_s")
            f.write(f"| `{r['fault']}` | {r.get('expected', '')} | {obs} | {'-' if safe is None else f'{safe:.3f}'} | "
                    f"{'ok' if not bad_logs else 'BAD: ' + '; '.join(bad_logs)} | {rec_txt} | {verdict} |\n")
    print(f"\n{len(rows) - len(findings)} of {len(rows)} as expected; findings: {', '.join(findings) or 'none'}")
    print(f"table: {os.path.join(out, 'campaign.json')}")
    return 1 if findings else 0


def main():
    global FAULT_AT
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("profiles"); p.add_argument("--base", required=True); p.add_argument("--out", required=True)
    p.add_argument("--at", type=float, default=FAULT_AT)
    j = sub.add_parser("judge"); j.add_argument("--fault", required=True); j.add_argument("--session", required=True)
    j.add_argument("--record-exe", required=True); j.add_argument("--at", type=float, default=FAULT_AT)
    t = sub.add_parser("table"); t.add_argument("--out", required=True); t.add_argument("faults", nargs="+")
    a = ap.parse_args()
    if a.cmd == "profiles":
        write_profiles(a.base, a.out, a.at)
    elif a.cmd == "judge":
        FAULT_AT = a.at
        print(json.dumps(judge(a.fault, a.session, a.record_exe), indent=1))
    else:
        sys.exit(table(a.out, a.faults))


if __name__ == "__main__":
    main()
