#!/usr/bin/python3
"""write_xdf.py SAMPLES.csv OUT.xdf [UNIT [TYPE]]: an XDF file written from the format's specification
(https://github.com/sccn/xdf/wiki/Specifications), not by the reader under test: a
"Marker" stream first (irregular, strings) and a 2-channel float32 stream named "Shimmer"
of type "GSR" (or TYPE) at 100 Hz (channels "ppg" and "eda"), its EDA from the CSV's one column, its
time stamps on an LSL clock starting at 5000 s with a clock offset of +0.25 s, and a
footer. The EDA channel's unit is UNIT (default microsiemens). Prints the EDA as the float32 values stored, one per line, for the comparison."""
import struct, sys

from xdf_writer import chunk, file_start, header, varlen


unit = sys.argv[3] if len(sys.argv) > 3 else "microsiemens"
stream_type = sys.argv[4] if len(sys.argv) > 4 else "GSR"
values = [float(r) for r in open(sys.argv[1]).read().split("\n")[1:] if r]
stored = [struct.unpack("<f", struct.pack("<f", v))[0] for v in values]
out = open(sys.argv[2], "wb")
out.write(file_start())
out.write(header(2, '<?xml version="1.0"?><info><name>Shimmer</name><type>' + stream_type + '</type>'
                    '<channel_count>2</channel_count><nominal_srate>100</nominal_srate>'
                    '<channel_format>float32</channel_format><desc><channels>'
                    '<channel><label>ppg</label></channel><channel><label>eda</label><unit>' + unit + '</unit></channel>'
                    '</channels></desc></info>'))
t0 = 5000.0
for start in range(0, len(values), 1000):  # one Samples chunk per 10 s
    block = values[start:start + 1000]
    body = struct.pack("<I", 2) + varlen(len(block))
    for k, v in enumerate(block):
        body += bytes([8]) + struct.pack("<d", t0 + (start + k) / 100.0)  # every stamp given
        body += struct.pack("<ff", 0.0, v)
    out.write(chunk(3, body))
out.write(chunk(4, struct.pack("<I", 2) + struct.pack("<dd", t0, 0.25)))
out.write(chunk(4, struct.pack("<I", 2) + struct.pack("<dd", t0 + len(values) / 100.0, 0.25)))
out.write(chunk(3, struct.pack("<I", 1) + varlen(1) + bytes([8]) + struct.pack("<d", t0 + 10.24) +
                varlen(5) + b"image"))
out.write(chunk(6, struct.pack("<I", 2) + b'<?xml version="1.0"?><info><sample_count>' +
                str(len(values)).encode() + b'</sample_count></info>'))
out.close()
print("sc_uS")
print("\n".join(repr(v) for v in stored))
