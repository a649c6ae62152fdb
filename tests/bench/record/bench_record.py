#!/usr/bin/env python3
"""bench_record.sh's helper (standard library only): /proc CPU snapshots, a WebSocket client of
teleop_dashboard, and the report (table + one JSON line).

  bench_record.py snap NAME=PID...                     one JSON line: utime+stime of each process and thread
  bench_record.py ws --port P --mode page|foxglove --seconds S --out FILE
                                                       a client of the dashboard: 'page' loads /, /dashboard.js and
                                                       /js/chart.min.js once and reads the page's WebSocket /live (what
                                                       the page's script reads); 'foxglove' speaks foxglove.websocket.v1
                                                       and subscribes to every advertised channel
  bench_record.py report --out DIR [--date D --machine M ...]
                                                       reads DIR/sessions.jsonl and the session folders, prints the
                                                       table, writes DIR/bench_record.json, prints it as the last line

CPU figures: (utime + stime) deltas from /proc/PID/stat and /proc/PID/task/TID/stat between two
snapshots, in clock ticks (SC_CLK_TCK, 10 ms), as % of one core over the wall time between them.
"""
import argparse
import base64
import csv
import glob
import hashlib
import http.client
import json
import os
import signal
import socket
import statistics
import struct
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "runtime"))
import cyclictest_summary  # noqa: E402  (tests/bench/runtime: one reading of cyclictest's JSON)


# ----------------------------------------------------------------------------------------- /proc
def _stat_ticks(path):
    with open(path) as f:
        s = f.read()
    rest = s[s.rindex(")") + 2:].split()  # rest[0] is field 3 (state); utime is field 14, stime 15
    return int(rest[11]) + int(rest[12])


def _tree_ticks(root_pid):
    """utime+stime of root_pid and all its living descendants (a browser's renderer and GPU processes)."""
    kids, ticks = {}, {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                st = f.read()
            rest = st[st.rindex(")") + 2:].split()
            kids.setdefault(int(rest[1]), []).append(int(d))
            ticks[int(d)] = int(rest[11]) + int(rest[12])
        except (OSError, ValueError):
            pass
    total, todo = 0, [root_pid]
    while todo:
        p = todo.pop()
        total += ticks.get(p, 0)
        todo.extend(kids.get(p, []))
    return total


def snap_at(offsets, pairs):
    """One snapshot at each offset (seconds after this process started), on CLOCK_MONOTONIC deadlines: one process
    started before the clients, so a slow shell on a loaded machine does not move the window."""
    t0 = time.monotonic()
    for off in offsets:
        dt = t0 + off - time.monotonic()
        if dt > 0:
            time.sleep(dt)
        snap(pairs)
        sys.stdout.flush()


def snap(pairs):
    row = {"t": time.monotonic(), "clk_tck": os.sysconf("SC_CLK_TCK"), "loadavg": open("/proc/loadavg").read().split()[:3],
           "procs": {}}
    for p in pairs:
        name, _, pid = p.partition("=")
        if not pid:
            continue
        try:
            d = {"pid": int(pid), "comm": open(f"/proc/{pid}/comm").read().strip(), "ticks": _stat_ticks(f"/proc/{pid}/stat"),
                 "threads": {}}
            for t in glob.glob(f"/proc/{pid}/task/*"):
                try:
                    d["threads"][os.path.basename(t)] = [open(t + "/comm").read().strip(), _stat_ticks(t + "/stat")]
                except OSError:
                    pass  # the thread ended between listing and reading
            d["tree_ticks"] = _tree_ticks(int(pid))
            row["procs"][name] = d
        except OSError as e:
            row["procs"][name] = {"error": str(e)}
    print(json.dumps(row))


CYCLONE_THREADS = ("recv", "recvMC", "recvUC", "tev", "gc", "lease", "dq.builtins", "dq.user", "xmit")


def thread_role(tid, pid, comm, proc_comm):
    if int(tid) == int(pid):
        return "main thread" + (" (the server: io_context, drain, frames, sockets)" if proc_comm.startswith("teleop_dashboar") else "")
    if comm.startswith(CYCLONE_THREADS):
        return f"Cyclone DDS '{comm}'" + (" (receive)" if comm.startswith("recv") else "")
    if comm == proc_comm:
        return "Fast DDS (its threads are unnamed: receive, events, discovery)"
    return f"'{comm}'"


def cpu_delta(a, b, name):
    """CPU of process `name` between snapshots a and b: total %, per thread % (threads that started after a count
    from 0; threads that ended before b are only in the total)."""
    pa, pb = a["procs"].get(name), b["procs"].get(name)
    if not pa or not pb or "error" in pa or "error" in pb:
        return None
    wall = b["t"] - a["t"]
    tck = b["clk_tck"]
    pct = lambda ticks: round(100.0 * ticks / tck / wall, 2)
    threads = []
    for tid, (comm, ticks) in pb["threads"].items():
        t0 = pa["threads"].get(tid, [comm, 0])[1]
        threads.append({"tid": int(tid), "comm": comm, "role": thread_role(tid, pb["pid"], comm, pb["comm"]),
                        "cpu_pct": pct(ticks - t0)})
    threads.sort(key=lambda t: -t["cpu_pct"])
    groups = {}
    for t in threads:
        dash = pb["comm"].startswith("teleop_dashboar")
        g = (("server (main thread)" if dash else "main thread") if t["role"].startswith("main") else
             "Cyclone DDS receive (recv*)" if t["comm"].startswith("recv") else
             "Cyclone DDS other (tev, gc, dq.*, ...)" if t["comm"].startswith(CYCLONE_THREADS) else
             ("Fast DDS (unnamed threads)" if dash else "unnamed threads (Fast DDS's, the writer thread)")
             if t["comm"] == pb["comm"] else "other")
        groups[g] = round(groups.get(g, 0.0) + t["cpu_pct"], 2)
    return {"wall_s": round(wall, 2), "cpu_pct": pct(pb["ticks"] - pa["ticks"]), "groups": groups, "threads": threads,
            "tree_cpu_pct": pct(pb.get("tree_ticks", 0) - pa.get("tree_ticks", 0))}


# ------------------------------------------------------------------------------------- WebSocket
GUID = b"258EAFA5-E914-47DA-95CA-C5AB0DC85B11"


class Ws:
    def __init__(self, port, path, protocol=None):
        self.s = socket.create_connection(("127.0.0.1", port), timeout=5)
        key = base64.b64encode(os.urandom(16))
        req = (f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
               f"Sec-WebSocket-Key: {key.decode()}\r\nSec-WebSocket-Version: 13\r\n")
        if protocol:
            req += f"Sec-WebSocket-Protocol: {protocol}\r\n"
        self.s.sendall((req + "\r\n").encode())
        buf = b""
        while b"\r\n\r\n" not in buf:
            d = self.s.recv(4096)
            if not d:
                raise RuntimeError("connection closed during the WebSocket handshake")
            buf += d
        head, self.buf = buf.split(b"\r\n\r\n", 1)
        lines = head.decode("latin-1").split("\r\n")
        if " 101 " not in lines[0] + " ":
            raise RuntimeError(f"WebSocket handshake refused: {lines[0]}")
        hdr = {ln.split(":", 1)[0].strip().lower(): ln.split(":", 1)[1].strip() for ln in lines[1:] if ":" in ln}
        want = base64.b64encode(hashlib.sha1(key + GUID).digest()).decode()
        if hdr.get("sec-websocket-accept") != want:
            raise RuntimeError("bad Sec-WebSocket-Accept")
        self.protocol = hdr.get("sec-websocket-protocol")
        self.s.settimeout(0.5)

    def _need(self, n):
        while len(self.buf) < n:
            d = self.s.recv(1 << 16)
            if not d:
                raise EOFError
            self.buf += d

    def _frame(self):
        self._need(2)
        b0, b1 = self.buf[0], self.buf[1]
        n, off = b1 & 0x7F, 2
        if n == 126:
            self._need(4); n = struct.unpack("!H", self.buf[2:4])[0]; off = 4
        elif n == 127:
            self._need(10); n = struct.unpack("!Q", self.buf[2:10])[0]; off = 10
        if b1 & 0x80:
            off += 4  # a server does not mask; skip a key if one is there (and do not unmask: not expected)
        self._need(off + n)
        payload, self.buf = self.buf[off:off + n], self.buf[off + n:]
        return bool(b0 & 0x80), b0 & 0x0F, payload

    def recv(self):
        """One message: (opcode, payload), reassembling fragments and answering pings. socket.timeout when idle."""
        data, op = b"", None
        while True:
            fin, opcode, payload = self._frame()
            if opcode == 0x9:
                self.send(payload, 0xA)
                continue
            if opcode == 0xA:
                continue
            if opcode == 0x8:
                return 0x8, payload
            if opcode != 0:
                op = opcode
            data += payload
            if fin:
                return op, data

    def send(self, payload, opcode=0x1):
        if isinstance(payload, str):
            payload = payload.encode()
        n = len(payload)
        hdr = bytearray([0x80 | opcode])
        if n < 126:
            hdr.append(0x80 | n)
        elif n < 65536:
            hdr.append(0x80 | 126); hdr += struct.pack("!H", n)
        else:
            hdr.append(0x80 | 127); hdr += struct.pack("!Q", n)
        m = os.urandom(4)
        hdr += m
        self.s.sendall(bytes(hdr) + bytes(b ^ m[i & 3] for i, b in enumerate(payload)))

    def close(self):
        try:
            self.send(struct.pack("!H", 1000), 0x8)
        except OSError:
            pass
        self.s.close()


class _Stop(Exception):
    pass


def _on_term(*_):
    raise _Stop


def ws_client(port, mode, seconds, out):
    """Runs `seconds` or until SIGTERM/SIGINT; writes its counts to `out` either way."""
    res = {"mode": mode, "port": port, "messages": 0, "bytes": 0, "text": 0, "binary": 0, "error": ""}
    t0 = time.monotonic()
    signal.signal(signal.SIGTERM, _on_term)
    signal.signal(signal.SIGINT, _on_term)
    frames, last_i, subscribed = 0, None, 0
    ws = None
    try:
        if mode == "page":  # what a browser fetches once when it opens the page
            got = {}
            for path in ("/", "/dashboard.js", "/js/chart.min.js"):
                c = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
                c.request("GET", path)
                r = c.getresponse()
                got[path] = [r.status, len(r.read())]
                c.close()
            res["http"] = got
            ws = Ws(port, "/live")
        else:
            ws = Ws(port, "/", "foxglove.websocket.v1")
            res["protocol"] = ws.protocol
        while time.monotonic() - t0 < seconds:
            try:
                op, data = ws.recv()
            except socket.timeout:
                continue
            if op == 0x8:
                res["error"] = "server closed the connection"
                break
            res["messages"] += 1
            res["bytes"] += len(data)
            if op == 0x1:
                res["text"] += 1
                j = json.loads(data)  # the page parses every push too
                if mode == "page" and j.get("op") == "frames":
                    frames += len(j.get("frames", []))
                    last_i = j.get("last", last_i)
                elif mode == "foxglove" and j.get("op") == "advertise" and not subscribed:
                    subs = [{"id": k + 1, "channelId": ch["id"]} for k, ch in enumerate(j["channels"])]
                    ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                    subscribed = len(subs)
            else:
                res["binary"] += 1
    except _Stop:
        pass
    except Exception as e:  # noqa: BLE001 - reported in the figure, not fatal to the bench
        res["error"] = f"{type(e).__name__}: {e}"
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if ws is not None:
        ws.close()
    res.update({"frames": frames, "last_frame": last_i} if mode == "page" else {"subscribed_channels": subscribed})
    res["seconds"] = round(time.monotonic() - t0, 2)
    with open(out, "w") as f:
        json.dump(res, f)


# ---------------------------------------------------------------------------------------- report
def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def load_snaps(path):
    try:
        return [json.loads(ln) for ln in open(path) if ln.strip()]
    except (OSError, ValueError):
        return []


def pctl(xs, q):
    """Nearest-rank percentile (q in 0..100) of a non-empty list."""
    s = sorted(xs)
    k = max(0, min(len(s) - 1, int(round(q / 100.0 * len(s) + 0.5)) - 1))
    return s[k]


LOOP_FIGURES = [("jitter_p50_us", "jitter p50 [us]", lambda l: l["jitter_us"]["p50"]),
                ("jitter_p99_us", "jitter p99 [us]", lambda l: l["jitter_us"]["p99"]),
                ("jitter_max_us", "jitter max [us]", lambda l: round(l["jitter_us"]["max"])),
                ("missed_deadlines", "missed deadlines", lambda l: l["missed_deadlines"])]


def cyclictest_row(path, seconds):
    """cyclictest in the session's window, in the loop figures' keys (None when it did not run)."""
    try:
        c = cyclictest_summary.summary(path, seconds)
    except (OSError, KeyError, ValueError):
        return None
    return {"jitter_p50_us": c["p50_us"], "jitter_p99_us": c["p99_us"], "jitter_max_us": c["max_us"],
            "missed_deadlines": c["missed"], "ticks": c["periods"]}


def fmt_spread(vals):
    if not vals:
        return "-"
    return f"{statistics.median(vals):g} [{min(vals):g}-{max(vals):g}]"


def replay_figures(rdir):
    """Per state channel of the replayed domain: recorded one-way delay (recorder's log time - the sample's stamp in
    the original recording) against the replayed one (the same on the replay domain's recording), matched by seq."""
    out = []
    for topic in ("leader", "follower"):
        dom = rdir_from_domain(rdir)
        orig = glob.glob(os.path.join(rdir, "orig_csv", f"*_d{dom}_rt_teleop_{topic}_state.csv"))
        rep = os.path.join(rdir, "rep_csv", f"rt_teleop_{topic}_state.csv")
        if not orig or not os.path.exists(rep):
            out.append({"channel": f"rt/teleop/{topic}/state", "error": "CSV missing"})
            continue

        def delays(path):
            d = {}
            with open(path) as f:
                for row in csv.DictReader(f):
                    d[int(row["seq"])] = (int(row["log_time_ns"]) - int(row["stamp_ns"])) / 1e6
            return d
        a, b = delays(orig[0]), delays(rep)
        common = sorted(set(a) & set(b))
        if not common:
            out.append({"channel": f"rt/teleop/{topic}/state", "error": "no seq in common"})
            continue
        diff = [b[s] - a[s] for s in common]
        ra, rb = [a[s] for s in common], [b[s] for s in common]
        r3 = lambda v: round(v, 3)
        out.append({"channel": f"rt/teleop/{topic}/state", "recorded": len(a), "replayed_received": len(b),
                    "matched": len(common), "missing": len(set(a) - set(b)),
                    "recorded_delay_ms": {"p50": r3(pctl(ra, 50)), "p99": r3(pctl(ra, 99)), "max": r3(max(ra))},
                    "replayed_delay_ms": {"p50": r3(pctl(rb, 50)), "p99": r3(pctl(rb, 99)), "max": r3(max(rb))},
                    "diff_ms": {"p50": r3(pctl(diff, 50)), "p99": r3(pctl(diff, 99)), "max": r3(max(diff)),
                                "min": r3(min(diff)), "abs_p99": r3(pctl([abs(x) for x in diff], 99))},
                    "p99_of_replayed_minus_p99_of_recorded_ms": r3(pctl(rb, 99) - pctl(ra, 99))})
    return out


def rdir_from_domain(rdir):
    m = load_json(os.path.join(rdir, "replay_meta.json")) or {}
    return m.get("from_domain", "*")


def report(a):
    out = a.out
    sessions = [json.loads(ln) for ln in open(os.path.join(out, "sessions.jsonl")) if ln.strip()]
    res = {"bench": "record", "date": a.date, "machine": a.machine, "loadavg_start": a.load_start, "loadavg_end": a.load_end,
           "session_s": a.seconds, "pairs": a.pairs, "scheduling": a.sched, "build": a.build}
    # ---- 1. loops without / with the recorder
    per = {"without": [], "with": []}
    rec_rows = []
    for s in sessions:
        if s["kind"] != "loops":
            continue
        row = {"session": s["name"], "pair": s["pair"], "loadavg": s["loadavg"], "rc": s["rc"]}
        for side in ("follower", "leader"):
            summ = load_json(os.path.join(out, s["dir"], side, "summary.json"))
            row[side] = None if summ is None else {k: f(summ["node"]["loop"]) for k, _, f in LOOP_FIGURES}
            if summ is not None:
                row[side]["ticks"] = summ["node"]["loop"]["ticks"]
        row["cyclictest"] = cyclictest_row(os.path.join(out, s["dir"], "cyclictest.json"), a.seconds - 3)  # its window: 2 s .. end - 1 s
        if s["cond"] == "with":
            r = load_json(os.path.join(out, s["dir"], "record.json"))
            snaps = load_snaps(os.path.join(out, s["dir"], "cpu.jsonl"))
            c = cpu_delta(snaps[0], snaps[-1], "record") if len(snaps) >= 2 else None
            row["recorder"] = None if r is None else {"received": r.get("received"), "written": r.get("written"),
                                                      "dropped": r.get("dropped"), "bytes": r.get("bytes"),
                                                      "cpu_pct": c["cpu_pct"] if c else None,
                                                      "cpu_groups": c["groups"] if c else None}
            rec_rows.append(row["recorder"])
        per[s["cond"]].append(row)
    figures = []
    all_pass = True
    for side in ("follower", "leader", "cyclictest"):
        for key, label, _ in LOOP_FIGURES:
            wo = [r[side][key] for r in per["without"] if r.get(side)]
            wi = [r[side][key] for r in per["with"] if r.get(side)]
            if not wo or not wi:
                figures.append({"side": side, "figure": key, "verdict": "no data"})
                all_pass = all_pass and side == "cyclictest"  # the instrument is not judged
                continue
            med = statistics.median(wi)
            if med > max(wo):
                v = "ABOVE"
                all_pass = all_pass and side == "cyclictest"
            elif med < min(wo):
                v = "below (better)"
            else:
                v = "within"
            figures.append({"side": side, "figure": key, "label": label, "without": wo, "with": wi,
                            "without_median": statistics.median(wo), "with_median": med,
                            "without_range": [min(wo), max(wo)], "with_range": [min(wi), max(wi)], "verdict": v})
    res["loops"] = {"rule": "a figure passes when the median of the 'with' sessions is not above the largest value of the "
                            "'without' sessions (within their min-max range, or below it)",
                    "sessions": per, "figures": figures, "verdict": "pass" if all_pass else "FAIL"}
    # ---- 2. replay
    rdir = os.path.join(out, "replay")
    rep = None
    if os.path.isdir(rdir):
        meta = load_json(os.path.join(rdir, "replay_meta.json")) or {}
        summ = load_json(os.path.join(rdir, "replay.json"))
        chans = replay_figures(rdir)
        worst = max([c["diff_ms"]["abs_p99"] for c in chans if "diff_ms" in c], default=None)
        rep = {"source": meta.get("source"), "from_domain": meta.get("from_domain"), "to_domain": meta.get("to_domain"),
               "loadavg": meta.get("loadavg"), "replay_summary": None if summ is None else
               {k: summ.get(k) for k in ("messages", "published", "stopped", "window_s", "lateness_ms")},
               "channels": chans, "worst_abs_diff_p99_ms": worst,
               "verdict": "no data" if worst is None else ("pass" if worst < 1.0 else "FAIL")}
    res["replay"] = rep
    # ---- 3. dashboard
    dash = []
    for s in sessions:
        if s["kind"] != "dashboard":
            continue
        snaps = load_snaps(os.path.join(out, s["dir"], "cpu.jsonl"))
        c = cpu_delta(snaps[0], snaps[-1], "dashboard") if len(snaps) >= 2 else None
        clients = [load_json(p) for p in sorted(glob.glob(os.path.join(out, s["dir"], "client_*.json")))]
        loops = {}
        for side in ("follower", "leader"):
            summ = load_json(os.path.join(out, s["dir"], side, "summary.json"))
            loops[side] = None if summ is None else {k: f(summ["node"]["loop"]) for k, _, f in LOOP_FIGURES}
        br = cpu_delta(snaps[0], snaps[-1], "chromium") if len(snaps) >= 2 else None
        if br:
            br = {"tree_cpu_pct": br["tree_cpu_pct"], "cpu_pct": br["cpu_pct"]}
        dash.append({"session": s["name"], "client": s["client"], "loadavg": s["loadavg"], "cpu": c, "clients": clients,
                     "browser_cpu": br,
                     "loops": loops, "note": s.get("note", "")})
    res["dashboard"] = dash
    if dash:
        main = dash[0]
        res["dashboard_verdict"] = ("no data" if not main["cpu"] else
                                    "pass" if main["cpu"]["cpu_pct"] < 10.0 else "FAIL")
    elif a.dash_skipped:
        res["dashboard_verdict"] = "skipped: " + a.dash_skipped
    # ---- table
    P = print
    P(f"\nbench_record: {a.date}, {a.machine}, load average {a.load_start} (start) / {a.load_end} (end); "
      f"{a.pairs} pairs of {a.seconds} s sessions, {a.sched}")
    P("\n1. the main job's loops without / with teleop_record (alternating sessions; median [min-max] over the sessions)")
    P(f"{'':30} {'without':>22} {'with':>22}  verdict")
    for f in figures:
        if "label" in f:
            P(f"{f['side'] + ' ' + f['label']:30} {fmt_spread(f['without']):>22} {fmt_spread(f['with']):>22}  {f['verdict']}")
    P(f"{'session load average (1 min)':30} {fmt_spread([float(r['loadavg'][0]) for r in per['without']]):>22} "
      f"{fmt_spread([float(r['loadavg'][0]) for r in per['with']]):>22}")
    if rec_rows and all(rec_rows):
        P(f"recorder: {fmt_spread([r['written'] for r in rec_rows])} samples written, "
          f"dropped {fmt_spread([r['dropped'] for r in rec_rows])}, CPU {fmt_spread([r['cpu_pct'] for r in rec_rows if r['cpu_pct'] is not None])} % of one core")
    if rec_rows and all(r and r.get("cpu_groups") for r in rec_rows):
        names = sorted({g for r in rec_rows for g in r["cpu_groups"]})
        P("recorder CPU by thread group [% of one core]: " + ", ".join(
            f"{g} {fmt_spread([r['cpu_groups'].get(g, 0.0) for r in rec_rows])}" for g in names
            if max(r["cpu_groups"].get(g, 0.0) for r in rec_rows) > 0))
    P(f"rule: {res['loops']['rule']}. Verdict: {res['loops']['verdict']}")
    if rep:
        P(f"\n2. replay at 1x of {rep['source']} (channels from domain {rep['from_domain']}) onto idle domain "
          f"{rep['to_domain']}, recorded there; one-way delay = recorder log time - sample stamp, matched by seq")
        P(f"{'channel':24} {'recorded p50/p99 [ms]':>22} {'replayed p50/p99 [ms]':>22} {'diff p50/p99/max [ms]':>24} {'|diff| p99':>10} {'matched':>14}")
        for c in chans:
            if "diff_ms" not in c:
                P(f"{c['channel']:24} {c.get('error')}")
                continue
            P(f"{c['channel']:24} {c['recorded_delay_ms']['p50']:>10.3f}/{c['recorded_delay_ms']['p99']:<11.3f} "
              f"{c['replayed_delay_ms']['p50']:>10.3f}/{c['replayed_delay_ms']['p99']:<11.3f} "
              f"{c['diff_ms']['p50']:>7.3f}/{c['diff_ms']['p99']:.3f}/{c['diff_ms']['max']:<8.3f} {c['diff_ms']['abs_p99']:>10.3f} "
              f"{c['matched']:>7}/{c['recorded']}")
        if rep["replay_summary"]:
            lt = rep["replay_summary"].get("lateness_ms") or {}
            P(f"teleop_replay's own lateness p50/p99/max [ms]: {lt.get('p50')}/{lt.get('p99')}/{lt.get('max')}, "
              f"published {rep['replay_summary'].get('published')} of {rep['replay_summary'].get('messages')}")
        P(f"bar: |replayed - recorded| p99 < 1 ms on every state channel. Verdict: {rep['verdict']}")
    P("\n3. teleop_dashboard CPU, % of one core (utime+stime over the window), main job running")
    if not dash:
        P(f"skipped: {a.dash_skipped}")
    for d in dash:
        c = d["cpu"]
        if not c:
            P(f"{d['session']}: no CPU figure"); continue
        P(f"{d['session']} ({d['client']}), {c['wall_s']} s, load {d['loadavg'][0]}: total {c['cpu_pct']} %")
        for g, v in sorted(c["groups"].items(), key=lambda kv: -kv[1]):
            P(f"    {g:44} {v:6.2f} %")
        br = d.get("browser_cpu")
        if br:
            P(f"    (the headless chromium itself, all its processes: {br['tree_cpu_pct']} %)")
        for cl in d["clients"]:
            if cl:
                extra = (f"{cl.get('frames')} frames" if cl["mode"] == "page" else f"{cl.get('subscribed_channels')} channels subscribed")
                P(f"    client {cl['mode']}: {cl['messages']} messages, {cl['bytes'] / 1e6:.1f} MB in {cl['seconds']} s, {extra}"
                  + (f", error: {cl['error']}" if cl["error"] else ""))
    if "dashboard_verdict" in res:
        P(f"bar: < 10 % of one core with a page connected. Verdict: {res['dashboard_verdict']}")
    with open(os.path.join(out, "bench_record.json"), "w") as f:
        json.dump(res, f, indent=1)
    # the JSON line: the figures without the per-thread lists
    short = dict(res)
    short["loops"] = {"rule": res["loops"]["rule"], "verdict": res["loops"]["verdict"],
                      "figures": [{k: f[k] for k in f if k != "label"} for f in figures]}
    short["dashboard"] = [{"session": d["session"], "client": d["client"], "loadavg": d["loadavg"],
                           "cpu_pct": d["cpu"]["cpu_pct"] if d["cpu"] else None, "groups": d["cpu"]["groups"] if d["cpu"] else None}
                          for d in dash]
    P("")
    P(json.dumps(short, separators=(",", ":")))
    failed = (not all_pass or (rep is not None and rep["verdict"] != "pass")
              or res.get("dashboard_verdict", "pass").startswith(("FAIL", "no data"))
              or any(sum(s["rc"].values()) for s in sessions))
    return 1 if failed else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("snap"); s.add_argument("--at", type=float, action="append"); s.add_argument("pids", nargs="*")
    w = sub.add_parser("ws")
    w.add_argument("--port", type=int, required=True); w.add_argument("--mode", choices=("page", "foxglove"), required=True)
    w.add_argument("--seconds", type=float, required=True); w.add_argument("--out", required=True)
    r = sub.add_parser("report")
    r.add_argument("--out", required=True)
    for k in ("date", "machine", "load-start", "load-end", "sched", "build", "dash-skipped"):
        r.add_argument("--" + k, default="")
    r.add_argument("--seconds", type=float, default=0); r.add_argument("--pairs", type=int, default=0)
    a = ap.parse_args()
    if a.cmd == "snap":
        snap_at(a.at, a.pids) if a.at else snap(a.pids)
    elif a.cmd == "ws":
        ws_client(a.port, a.mode, a.seconds, a.out)
    else:
        sys.exit(report(a))


if __name__ == "__main__":
    main()
