#!/usr/bin/env python3
"""cyclictest's JSON (--json, one thread, -h histogram) as the loop figures our nodes report.

cyclictest's latency and PeriodicLoop's jitter_us are the same quantity (wake-up minus the absolute
deadline), so the two read side by side. Missed: wake-ups later than one period (1000 us) plus the
periods cyclictest skipped after an overrun, of seconds * 1000 periods.
  cyclictest_summary.py OUT.json SECONDS [LABEL] [--json]
"""
import json
import sys


def summary(path, seconds, period_us=1000):
    t = json.load(open(path))["thread"]["0"]
    hist = {int(k): int(v) for k, v in t["histogram"].items()}
    cycles = int(t["cycles"])
    inside = sum(hist.values())
    periods = int(round(float(seconds) * 1e6 / period_us))

    def pct(q):
        need, seen = q * cycles, 0
        for us in sorted(hist):
            seen += hist[us]
            if seen >= need:
                return us
        return int(t["max"])  # in the overflow: the largest seen is the bound we know

    missed = sum(c for us, c in hist.items() if us > period_us) + (cycles - inside) + max(0, periods - cycles)
    return {"p50_us": pct(0.5), "p99_us": pct(0.99), "max_us": int(t["max"]), "missed": missed,
            "periods": periods, "cycles": cycles}


def main(argv):
    args = [a for a in argv if a != "--json"]
    if len(args) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    label = args[2] if len(args) > 2 else "cyclictest"
    try:
        r = summary(args[0], args[1])
    except (OSError, KeyError, ValueError) as e:
        print(f"{label}: no cyclictest result ({e})")
        return 1
    if "--json" in argv:
        print(json.dumps(dict(label=label, **r)))
    else:
        print(f"{label:<28} p50 {r['p50_us']:>6} p99 {r['p99_us']:>6} max {r['max_us']:>6} us  "
              f"missed {r['missed']} of {r['periods']}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
