#!/usr/bin/python3
"""write_edf.py SAMPLES.csv OUT.edf PHYSICAL.csv [UNIT PHYSMAX]: an EDF file (written from the
format's specification, Kemp et al. 1992, not by the reader under test) with two signals at
100 Hz, EDA (physical dimension UNIT, default uS, 16-bit over 0 to PHYSMAX, default 40)
from the CSV's one column and a silent Resp channel; and the EDA's physical values as EDF
readers compute them (dig x cal + off), exactly, as CSV."""
import struct, sys, math
def field(s, n): return s.ljust(n)[:n].encode('ascii')
def write(path, rate, eda_values, label='EDA', dim='uS', physmax=40.0):
    n = len(eda_values); rec_dur = 1; spr = int(rate * rec_dur); nrec = n // spr
    ns = 2
    physmin, digmin, digmax = 0.0, -32768, 32767
    h = field('0', 8) + field('X X X X', 80) + field('Startdate 01-JAN-2020 X X X', 80) + field('01.01.20', 8) + field('10.00.00', 8)
    h += field(str(256 + 256 * ns), 8) + field('', 44) + field(str(nrec), 8) + field(str(rec_dur), 8) + field(str(ns), 4)
    labels = [label, 'Resp']; dims = [dim, 'mV']
    for k in range(ns): h += field(labels[k], 16)
    for k in range(ns): h += field('', 80)
    for k in range(ns): h += field(dims[k], 8)
    for k in range(ns): h += field(repr(physmin) if k == 0 else '-1', 8)
    for k in range(ns): h += field(repr(physmax) if k == 0 else '1', 8)
    for k in range(ns): h += field(str(digmin), 8)
    for k in range(ns): h += field(str(digmax), 8)
    for k in range(ns): h += field('', 80)
    for k in range(ns): h += field(str(spr), 8)
    for k in range(ns): h += field('', 32)
    cal = (physmax - physmin) / (digmax - digmin); off = physmin - cal * digmin
    digital = [max(digmin, min(digmax, round((v - off) / cal))) for v in eda_values[:nrec * spr]]
    with open(path, 'wb') as f:
        f.write(h)
        for r in range(nrec):
            f.write(struct.pack('<%dh' % spr, *digital[r * spr:(r + 1) * spr]))
            f.write(struct.pack('<%dh' % spr, *[0] * spr))
    return [d * cal + off for d in digital]
if __name__ == '__main__':
    values = [float(r) for r in open(sys.argv[1]).read().split('\n')[1:] if r]
    unit, physmax = (sys.argv[4], float(sys.argv[5])) if len(sys.argv) > 4 else ('uS', 40.0)
    phys = write(sys.argv[2], 100, values, dim=unit, physmax=physmax)
    open(sys.argv[3], 'w').write('sc_uS\n' + ''.join(repr(v) + '\n' for v in phys))
