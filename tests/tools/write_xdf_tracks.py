#!/usr/bin/python3
"""write_xdf_tracks.py ROBOT.csv OUT.xdf ROBOT_OUT.csv HEAD_OUT.csv: an XDF file written from
the format's specification (https://github.com/sccn/xdf/wiki/Specifications), not by the
reader under test, holding a tracker session as a lab records it: a "Markers" stream, a
3-channel float32 stream "DroneMocap" of type "Mocap" whose channels are labelled z, x, y
(in that order, to test the choice by label) with the robot's positions at their irregular
time stamps, and a 3-channel unlabelled stream "HeadTracker" of type "Position" at 50 Hz
with a head swaying by a few cm around (0, 0, 1.6) m. Time stamps are on an LSL clock that
equals the CSV's, with a clock offset of 0 s (so the comparison is exact). Writes the
values as stored (float32) to ROBOT_OUT.csv and HEAD_OUT.csv, for the comparison."""
import csv, math, struct, sys

from xdf_writer import chunk, file_start, header, varlen


def f32(v):
    return struct.unpack("<f", struct.pack("<f", v))[0]


def samples(stream_id, rows):  # rows: (t, [values]); one Samples chunk per 500 rows
    out = b""
    for start in range(0, len(rows), 500):
        block = rows[start:start + 500]
        body = struct.pack("<I", stream_id) + varlen(len(block))
        for t, values in block:
            body += bytes([8]) + struct.pack("<d", t) + b"".join(struct.pack("<f", v) for v in values)
        out += chunk(3, body)
    return out


robot = [(float(r["t_s"]), float(r["x_m"]), float(r["y_m"]), float(r["z_m"]))
         for r in csv.DictReader(open(sys.argv[1]))]
t0, t1 = robot[0][0], robot[-1][0]
head = []
for k in range(int((t1 - t0) * 50) + 1):
    t = t0 + k / 50
    head.append((t, 0.03 * math.sin(t / 3), 0.02 * math.cos(t / 5), 1.6 + 0.01 * math.sin(t)))
out = open(sys.argv[2], "wb")
out.write(file_start())
out.write(header(2, '<?xml version="1.0"?><info><name>DroneMocap</name><type>Mocap</type>'
                    '<channel_count>3</channel_count><nominal_srate>0</nominal_srate>'
                    '<channel_format>float32</channel_format><desc><channels>'
                    '<channel><label>z</label></channel><channel><label>x</label></channel>'
                    '<channel><label>y</label></channel></channels></desc></info>'))
out.write(header(3, '<?xml version="1.0"?><info><name>HeadTracker</name><type>Position</type>'
                    '<channel_count>3</channel_count><nominal_srate>50</nominal_srate>'
                    '<channel_format>float32</channel_format></info>'))
out.write(samples(2, [(t, [z, x, y]) for t, x, y, z in robot]))
out.write(samples(3, [(t, [x, y, z]) for t, x, y, z in head]))
out.write(chunk(3, struct.pack("<I", 1) + varlen(1) + bytes([8]) + struct.pack("<d", t0 + 1.0) +
                varlen(5) + b"start"))
for stream_id in (2, 3):
    out.write(chunk(4, struct.pack("<I", stream_id) + struct.pack("<dd", t0, 0.0)))
    out.write(chunk(4, struct.pack("<I", stream_id) + struct.pack("<dd", t1, 0.0)))
out.close()
for path, rows in ((sys.argv[3], robot), (sys.argv[4], head)):
    with open(path, "w") as f:
        f.write("t_s,x_m,y_m,z_m\n")
        for t, x, y, z in rows:
            f.write(f"{t!r},{f32(x)!r},{f32(y)!r},{f32(z)!r}\n")
