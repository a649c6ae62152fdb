#!/usr/bin/env python3
"""Writes the seed corpus for the bridge fuzz targets (run once; the output is committed)."""
import os, struct, sys
here = os.path.dirname(os.path.abspath(__file__))

def crc(data):
    c = 0xFFFF
    for b in data:
        c ^= b << 8
        for _ in range(8):
            c = ((c << 1) ^ 0x1021) & 0xFFFF if c & 0x8000 else (c << 1) & 0xFFFF
    return c

def cobs(data):
    out, block = bytearray(), bytearray()
    for b in data:
        if b == 0:
            out.append(len(block) + 1); out += block; block = bytearray()
        else:
            block.append(b)
            if len(block) == 254:
                out.append(255); out += block; block = bytearray()
    out.append(len(block) + 1); out += block
    return bytes(out)

def frame(t, seq, body, version=1):
    raw = bytes([version, t]) + struct.pack('<H', seq) + body
    return cobs(raw + struct.pack('<H', crc(raw))) + b'\x00'

def write(sub, name, data):
    with open(os.path.join(here, 'corpus', sub, name), 'wb') as f:
        f.write(data)

cfg = frame(2, 1, struct.pack('<HHHHHB', 100, 200, 1450, 10000, 1000, 3))
duties = frame(1, 2, struct.pack('<Bhhh', 3, 2500, -10000, 0))
write('deframer', 'configure_duties', b'\x00' + cfg + duties + frame(3, 3, b''))
write('deframer', 'clear_vent', frame(5, 1, b'') + duties + frame(4, 2, b'') + duties)
write('deframer', 'garbage_then_frame', bytes(range(1, 200)) + b'\x00' + duties)
write('deframer', 'bad_version', frame(3, 9, b'', version=2))
write('deframer', 'telemetry', frame(0x84, 300, struct.pack('<IHHHHB', 1, 2, 1, 0, 0, 1) + struct.pack('<hHH', 100, 5, 0)))
write('deframer', 'get_hello_bad_config', frame(6, 1, b'') + frame(2, 2, struct.pack('<HHHHHB', 5, 1, 0, 20000, 0, 9)))

def rb():
    return struct.pack('<i3f4ffh', 7, .1, .2, .3, 0, 0, .6, .8, .0005, 1)

def lm(i, occl):
    return struct.pack('<i3ffHf', (1 << 16) | i, .5, .6, .7, .012, 1 if occl else 0, .0001)

def suffix(v41):
    s = struct.pack('<IIdQQQ', 1, 0, 12.5, 1000000, 1000100, 1000200)
    if v41: s += struct.pack('<II', 1700000000, 5)
    return s + struct.pack('<hi', 0, 0)

def sect(n, body, v41):
    return struct.pack('<i', n) + (struct.pack('<i', len(body)) if v41 else b'') + body

def frame_payload(v41, busy):
    p = struct.pack('<i', 42)
    p += sect(1, b'rig\x00' + struct.pack('<i6f', 2, 1, 2, 3, 4, 5, 6), v41) if busy else sect(0, b'', v41)
    p += sect(0, b'', v41)
    p += sect(2 if busy else 1, rb() * (2 if busy else 1), v41)
    p += sect(1, struct.pack('<ii', 3, 1) + rb(), v41) if busy else sect(0, b'', v41)
    if v41: p += sect(1, b'\xee' * 10, True) if busy else sect(0, b'', True)
    p += sect(2, lm(1, False) + lm(2, True), v41) if busy else sect(0, b'', v41)
    p += sect(0, b'', v41)
    p += sect(1, struct.pack('<iiifi3f', 11, 2, 1, 1.0, 3, 1, 2, 3), v41) if busy else sect(0, b'', v41)
    return p + suffix(v41)

def packet(mid, payload):
    return struct.pack('<HH', mid, len(payload)) + payload

# version selector byte: 0 -> 3.0, 1 -> 3.1, 2 -> 4.0, 3 -> 4.1
write('natnet', 'one_rb_31', b'\x01' + packet(7, frame_payload(False, False)))
write('natnet', 'one_rb_41', b'\x03' + packet(7, frame_payload(True, False)))
write('natnet', 'busy_31', b'\x01' + packet(7, frame_payload(False, True)))
write('natnet', 'busy_41', b'\x03' + packet(7, frame_payload(True, True)))
info = b'Motive'.ljust(256, b'\x00') + bytes([3, 1, 0, 0, 4, 1, 0, 0]) + struct.pack('<QHB', 10000000, 1511, 1) + bytes([239, 255, 42, 99])
write('natnet', 'server_info', b'\x03' + packet(1, info))
assert len(frame_payload(False, False)) == 116 and len(frame_payload(True, False)) == 160
print('corpus written')
