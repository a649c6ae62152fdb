#!/usr/bin/env python3
"""Writes the binary seeds of the campaign's fuzz targets (the YAML and text seeds are copies
of the project's own files, see docs/fuzz.md):

  corpus/fuzz_natnet_modeldef/   NAT_MODELDEF payloads for NatNet 3.0, 3.1, 4.0 and 4.1
                                 (byte 0 picks the version, as the target reads it)
  corpus/fuzz_sample_validation/ CDR-encoded samples of the five topic types, in the target's
                                 record format (byte 0: rules; records [type][writer][dt][len][cdr])

Usage: tests/fuzz/campaign/make_corpus.py   (rewrites the seeds; regress-* inputs are kept)
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))

# ---------------------------------------------------------------- NatNet MODELDEF
VERSIONS = {(3, 0): 0, (3, 1): 1, (4, 0): 2, (4, 1): 3}


def cstr(s):
    return s.encode() + b"\0"


def rigid_body(name, rb_id, parent, markers, v):
    b = cstr(name) + struct.pack("<ii3f", rb_id, parent, 0.0, 0.01, 0.02)
    b += struct.pack("<i", len(markers))
    for i, _ in enumerate(markers):
        b += struct.pack("<3f", 0.01 * i, 0.0, 0.005)
    for i, _ in enumerate(markers):
        b += struct.pack("<i", i + 1)
    if v >= (4, 0):
        for m in markers:
            b += cstr(m)
    return b


def dataset(kind, body, v):
    head = struct.pack("<i", kind)
    if v == (4, 1):
        head += struct.pack("<i", len(body))
    return head + body


def modeldef(v, with_others):
    sets = []
    sets.append(dataset(0, cstr("arm") + struct.pack("<i", 3) + cstr("m1") + cstr("m2") + cstr("m3"), v))
    for i, name in enumerate(["base", "seg1", "seg2"]):
        sets.append(dataset(1, rigid_body(name, i + 1, -1 if i == 0 else i, ["a", "b", "c"], v), v))
    if with_others:
        bones = [rigid_body("bone%d" % i, 10 + i, 9 + i, ["x"], v) for i in range(2)]
        sets.append(dataset(2, cstr("skel") + struct.pack("<ii", 7, len(bones)) + b"".join(bones), v))
        plate = struct.pack("<i", 1) + cstr("FP-1") + b"\0" * (4 * (2 + 3 + 144 + 12)) + struct.pack("<ii", 1, 0)
        plate += struct.pack("<i", 2) + cstr("Fx") + cstr("Fy")
        sets.append(dataset(3, plate, v))
        dev = struct.pack("<i", 2) + cstr("daq") + cstr("SN-9") + struct.pack("<ii", 1, 0) + struct.pack("<i", 1) + cstr("ch0")
        sets.append(dataset(4, dev, v))
        sets.append(dataset(5, cstr("cam1") + b"\0" * 28, v))
        if v == (4, 1):
            sets.append(dataset(6, b"asset-body", v))  # an asset: skipped by its size
    return struct.pack("<i", len(sets)) + b"".join(sets)


def write(folder, name, data):
    d = os.path.join(HERE, "corpus", folder)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


for v, idx in VERSIONS.items():
    for others in (False, True):
        write("fuzz_natnet_modeldef", "modeldef_%d%d%s" % (v[0], v[1], "_all" if others else ""),
              bytes([idx]) + modeldef(v, others))
# A response payload ("Bitstream,4.1"), which the target also parses.
write("fuzz_natnet_modeldef", "response_bitstream", bytes([3]) + cstr("Bitstream,4.1"))


# ---------------------------------------------------------------- CDR samples
class Cdr:
    """Fast CDR, DDS_CDR little endian: 4-byte encapsulation, alignment from after it."""

    def __init__(self):
        self.b = bytearray()

    def align(self, n):
        while len(self.b) % n:
            self.b.append(0)

    def put(self, fmt, *vals):
        size = struct.calcsize("<" + fmt.lstrip("0123456789"))
        self.align(size)
        self.b += struct.pack("<" + fmt, *vals)
        return self

    def string(self, s):
        raw = s.encode() + b"\0"
        self.put("I", len(raw))
        self.b += raw
        return self

    def bytes(self):
        return b"\x00\x01\x00\x00" + bytes(self.b)


def state(role, seq, stamp, dim=3, energy=0.5):
    c = Cdr().put("B", role).put("I", 7).put("Q", seq).put("q", stamp).put("q", 1_000_000).put("B", dim)
    c.put("3d", 0.1, 0.2, 0.3).put("3d", 0.0, 0.01, 0.0).put("3d", 1.0, 0.0, -1.0).put("8d", *[0.1 * i for i in range(8)])
    return c.put("B", 4).put("d", energy).bytes()


def announce(role, name="elbow3_sim/spatial2_sim"):
    c = Cdr().put("I", 2).put("B", role).put("I", 7).put("B", 3)
    c.put("6d", 1000.0, 1.0, 1.0, 0.1, 0.3, 0.4)
    return c.string(name).bytes()


def monitor(role, seq):
    c = Cdr().put("B", role).put("I", 7).put("Q", seq).put("q", 5_000_000).put("B", 1)
    c.put("8d", *[0.5] * 8).put("B", 2).put("I", 0).put("I", 0).put("I", 1).put("B", 0).put("d", 0.012)
    return c.bytes()


def clock(role, cid):
    return Cdr().put("B", role).put("Q", cid).put("q", 10).put("q", 20).put("q", 30).bytes()


def command(seq, engaged=1):
    return Cdr().put("I", 3).put("Q", seq).put("q", 99).put("B", 3).put("3d", 0.1, 0.0, 0.2).put("B", engaged).bytes()


def record(kind, writer, dt_ms, payload):
    return struct.pack("<BBhH", kind, writer, dt_ms, len(payload)) + payload


LEADER = 1
base_ns = 1_700_000_000_000_000_000
# Rules byte: bit0 expect leader, bit1 expected dim (bit2: 3), bit3 max_abs 100, bit4 no seq check.
for rules, name in ((0b01011, "rules_leader_dim2_bound"), (0b01111, "rules_leader_dim3_bound"), (0b00001, "rules_leader_any")):
    stream = bytes([rules])
    for s in range(1, 6):
        stream += record(0, 1, 1, state(LEADER, s, base_ns + s * 1_000_000, dim=3 if rules & 4 else 2))
    stream += record(1, 2, 0, announce(LEADER))
    stream += record(2, 3, 1, monitor(LEADER, 1)) + record(2, 3, 1, monitor(LEADER, 2))
    stream += record(3, 4, 0, clock(LEADER, 1))
    stream += record(4, 5, 1, command(1)) + record(4, 5, 1, command(2, 0))
    write("fuzz_sample_validation", name, stream)
# A restarted peer (seq back to 1, later origin), a duplicate and an old sample.
stream = bytes([0b01111])
for s in (1, 2, 2, 1, 3):
    stream += record(0, 1, 1, state(LEADER, s, base_ns + s * 1_000_000))
for s in (1, 2):
    stream += record(0, 1, 1, state(LEADER, s, base_ns + 5_000_000_000 + s * 1_000_000))
write("fuzz_sample_validation", "restart_dup_old", stream)
# One of each type alone.
write("fuzz_sample_validation", "one_state", bytes([0b01111]) + record(0, 1, 0, state(LEADER, 1, base_ns)))
write("fuzz_sample_validation", "one_announce", bytes([0b01111]) + record(1, 1, 0, announce(LEADER)))
write("fuzz_sample_validation", "one_monitor", bytes([0b01111]) + record(2, 1, 0, monitor(LEADER, 1)))
write("fuzz_sample_validation", "one_clock", bytes([0b01111]) + record(3, 1, 0, clock(LEADER, 1)))
write("fuzz_sample_validation", "one_command", bytes([0b01111]) + record(4, 1, 0, command(1)))


# ---------------------------------------------------------------- dictionaries
# The keys and enum values each loader knows: every identifier-like string literal of its
# sources (the schema is the code), plus YAML's own syntax tokens. The YAML mutator
# (fuzz_support.hpp) reads the same file through -dict= for its key renames and inserts.
import re

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
YAML_SYNTAX = [": ", "- ", "{", "}", "[", "]", ", ", "&a ", "*a", "!!str ", "!!map", "? ", "<<: ", "|\n", ">\n",
               "---\n", "...\n", "#", "'", '"', "~", ".inf", "-.inf", ".nan", "null", "true", "false", "0x", "1e308",
               "1e309", "-1", "18446744073709551616", "\t", "\\n"]
SOURCES = {
    "fuzz_scenario_yaml": ["sim/src/scenario.cpp", "sim/src/monitor_wiring.cpp", "sim/src/model_factory.cpp",
                           "core/monitor/src/config_yaml.cpp", "core/delay/src/profile_yaml.cpp", "core/model/src/presets.cpp"],
    "fuzz_qos_yaml": ["transport/src/qos.cpp"],
    "fuzz_link_profile_yaml": ["delay_emulator/src/profile.cpp", "core/delay/src/profile_yaml.cpp", "transport/src/qos.cpp"],
    "fuzz_monitor_yaml": ["core/monitor/src/config_yaml.cpp"],
    "fuzz_calibration_yaml": ["bridge/src/torque_map.cpp"],
    "fuzz_rig_yaml": ["bridge/src/hardware_plant.cpp", "bridge/src/torque_map.cpp"],
}
EXTRA = {
    "fuzz_link_profile_yaml": ["link", "playout", "trace.txt", "topics", "state", "announce", "monitor", "clock"],
    "fuzz_rig_yaml": ["calibration_emulated.yaml", "calibration.yaml", "4.1", "3.0"],
    "fuzz_scenario_yaml": ["monitor", "link", "playout", "supervise", "peer_timeout_s", "peer_timeout_ms"],
}


def literals(path):
    with open(os.path.join(ROOT, path)) as f:
        text = f.read()
    return sorted(set(m for m in re.findall(r'"([A-Za-z_][A-Za-z0-9_]*)"', text)))


def dict_line(tok):
    esc = "".join(c if 32 <= ord(c) < 127 and c not in '"\\' else "\\x%02x" % ord(c) for c in tok)
    return '"%s"' % esc


for target, srcs in SOURCES.items():
    toks = []
    for s in srcs:
        toks += literals(s)
    toks += EXTRA.get(target, [])
    toks = sorted(set(toks))
    with open(os.path.join(HERE, "dict", target + ".dict"), "w") as f:
        f.write("# libFuzzer dictionary for %s: the loader's keys and values (string literals of %s),\n"
                "# then YAML syntax. Written by tests/fuzz/campaign/make_corpus.py.\n" % (target, ", ".join(srcs)))
        for t in toks:
            f.write(dict_line(t) + "\n")
            f.write(dict_line(t + ": ") + "\n")
        for t in YAML_SYNTAX:
            f.write(dict_line(t) + "\n")

# The command line: every option of node/src/options.cpp and the follower's two, and the
# override syntax.
opts = []
for s in ("node/src/options.cpp", "follower/main.cpp"):
    with open(os.path.join(ROOT, s)) as f:
        opts += re.findall(r'"(?:!)?((?:-[a-z],)?--[a-z-]+)"', f.read())
opts = sorted(set(o.split(",")[-1] for o in opts))
with open(os.path.join(HERE, "dict", "fuzz_cli_overrides.dict"), "w") as f:
    f.write("# libFuzzer dictionary for fuzz_cli_overrides: the nodes' options (node/src/options.cpp,\n"
            "# follower/main.cpp), values, and scenario keys for --set. Written by make_corpus.py.\n")
    for o in opts + ["-q", "--help", "-h", "--version", "--set", "--config", "--plant"]:
        f.write(dict_line(o) + "\n")
        f.write(dict_line(o + "=") + "\n")
    for v in ["fastdds", "cyclonedds", "sim", "hardware", "scenario", "spacemouse", "gamepad", "browser",
              "sim/scenarios/spatial_rtsbt.yaml", "deploy/qos/default.yaml", "bridge/config/rig_emulated.yaml", "=", ".",
              "0", "-1", "1e308", "nan", "inf", "99", "232", "[1, 2]", "{a: 1}"]:
        f.write(dict_line(v) + "\n")
    for k in literals("sim/src/scenario.cpp"):
        f.write(dict_line(k + ".") + "\n")
        f.write(dict_line(k + "=") + "\n")

# NatNet: the dataset types and a few counts, little endian.
with open(os.path.join(HERE, "dict", "fuzz_natnet_modeldef.dict"), "w") as f:
    f.write("# libFuzzer dictionary for fuzz_natnet_modeldef: dataset types and counts (int32 LE).\n")
    for v in (0, 1, 2, 3, 4, 5, 6, 7, -1, 0x7FFFFFFF, 16, 644):
        f.write(dict_line(struct.pack("<i", v).decode("latin-1")) + "\n")
    f.write(dict_line("Bitstream,") + "\n")
