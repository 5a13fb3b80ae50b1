#!/usr/bin/env bash
# eda-preprocess end to end: the three methods on the sample study and on a real recording
# exported without time stamps, reports against their schema, event measures, and every
# kind of bad input (exit 65 with file:line:column, or 64/66/74; never a partial output).
source "$(dirname "$0")/lib.sh"
P01="$SRC/sample_data/study/P01"
REAL="$SRC/tests/data/eda/A_eventrelated_100hz.csv"
E="$BIN/eda-preprocess"

for method in cda cvx highpass; do
  expect 0 "^eda-preprocess: $method: tau" "$E" "$P01/eda.csv" --method "$method" --report "$TMP/$method.json" \
    --events "$P01/events.csv" --measures "$TMP/$method-events.csv"
  check "$method: header" grep -qx 't_s,sc_uS,tonic_uS,phasic_uS,driver' <(head -1 "$TMP/out")
  check "$method: one row per sample" test "$(wc -l < "$TMP/out")" -eq "$(wc -l < "$P01/eda.csv")"
  validate eda-report.schema.json "$TMP/$method.json"
  check "$method: one row of measures per event" \
    test "$(wc -l < "$TMP/$method-events.csv")" -eq "$(wc -l < "$P01/events.csv")"
  check "$method: measures header" grep -qx \
    'onset_s,label,scr_count,latency_s,amplitude_sum_uS,iscr_uS,mean_driver_uS_s,max_driver_uS_s,mean_tonic_uS,ttp_scr_count,ttp_latency_s,ttp_amplitude_sum_uS,global_mean_uS,global_max_deflection_uS,end_s' \
    <(head -1 "$TMP/$method-events.csv")
done
# Windows 1 to 4 s after each flight's start, the robot still 150 m out: what they hold is
# the participant's own activity (some SCRs; the unit tests check the counts against
# Ledalab's on a real recording). The measures are those of Ledalab's export: ISCR and
# PhasicMax never negative, TTP rises at least --scr-min, the global mean the SC's.
"$PY" - "$TMP/cda-events.csv" <<'PYEOF' || fail "cda: the event measures"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert sum(int(r["scr_count"]) for r in rows) >= 1, rows
for r in rows:
    assert float(r["iscr_uS"]) >= 0 and float(r["max_driver_uS_s"]) >= 0, r
    assert float(r["mean_tonic_uS"]) > 0 and float(r["global_mean_uS"]) > 0, r
    assert float(r["global_max_deflection_uS"]) >= 0, r
    assert int(r["ttp_scr_count"]) == 0 or float(r["ttp_amplitude_sum_uS"]) >= 0.01 * int(r["ttp_scr_count"]), r
    assert (r["latency_s"] == "") == (int(r["scr_count"]) == 0), r
PYEOF

# A NeuroKit-style export: a column of uS and no time, the rate given; also from stdin.
expect 0 "" "$E" "$REAL" --rate 100 --fixed-tau --tau1 0.544 --tau2 2.016 -o "$TMP/real.csv"
check "real: t_s from --rate" grep -q '^0.01,' "$TMP/real.csv"
expect 0 "" bash -c "cat '$REAL' | '$E' - --rate 100 --method cvx"
check "stdin gives data on stdout" test "$(wc -l < "$TMP/out")" -eq 15001
"$PY" - "$TMP/real.csv" <<'PYEOF' || fail "real recording: finite, tonic below SC"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for r in rows:
    v = [float(r[k]) for k in ("sc_uS", "tonic_uS", "phasic_uS", "driver")]
    assert all(math.isfinite(x) for x in v), r
    assert v[1] <= v[0] + 0.03, r
PYEOF
expect 65 "no t_s column: give the sampling rate with --rate" "$E" "$REAL"
expect 65 "no column 'EDA'" "$E" "$REAL" --rate 100 --column EDA

# Bad input: a message naming the place, exit 65, and no output file.
printf '' > "$TMP/empty.csv"
printf 't_s,sc_uS\n0,5\n' > "$TMP/single.csv"
"$PY" - "$TMP" <<'PYEOF'
import math, sys
d = sys.argv[1]
def write(name, rows, header="t_s,sc_uS"):
    open(f"{d}/{name}", "w").write(header + "\n" + "".join(f"{a},{b}\n" for a, b in rows))
base = [(i / 10, 5 + 0.1 * math.sin(i / 30)) for i in range(3000)]
write("nan.csv", base[:100] + [(10.0, "nan")] + base[101:])
write("negative.csv", base[:200] + [(20.0, -1.0)] + base[201:])
write("backwards.csv", base[:300] + [(29.0, 5.0)] + base[301:])
write("duplicate.csv", base[:300] + [(29.9, 5.0)] + base[301:])
write("short.csv", base[:300])
write("flat.csv", [(t, 5.0) for t, _ in base])
write("counts.csv", [(t, 1e5 * v) for t, v in base])
PYEOF
expect 65 "empty.csv" "$E" "$TMP/empty.csv" -o "$TMP/bad.csv"
expect 65 "single.csv.*fewer than 3 samples" "$E" "$TMP/single.csv" -o "$TMP/bad.csv"
expect 65 "nan.csv:102:[0-9]+: non-finite" "$E" "$TMP/nan.csv" -o "$TMP/bad.csv"
expect 65 "negative.csv:202:[0-9]+: .*outside the skin conductance range 0 to 100 uS" "$E" "$TMP/negative.csv" -o "$TMP/bad.csv"
expect 65 "backwards.csv:302:[0-9]+: time goes backwards" "$E" "$TMP/backwards.csv" -o "$TMP/bad.csv"
expect 65 "duplicate.csv:302:[0-9]+: duplicate time stamp" "$E" "$TMP/duplicate.csv" -o "$TMP/bad.csv"
expect 65 "too short for CDA" "$E" "$TMP/short.csv" -o "$TMP/bad.csv"
head -100 "$TMP/nan.csv" > "$TMP/ten-s.csv"
expect 65 "ten-s.csv: the recording is too short for cvx: .*\\(the recording has [0-9.]+ s at [0-9.]+ Hz\\)" "$E" "$TMP/ten-s.csv" --method cvx -o "$TMP/bad.csv"
expect 65 "too short for a 0.05 Hz high-pass" "$E" "$TMP/ten-s.csv" --method highpass -o "$TMP/bad.csv"
expect 65 "flat line" "$E" "$TMP/flat.csv" -o "$TMP/bad.csv"
check "no output is left by a failure" test ! -e "$TMP/bad.csv"
expect 65 "counts.csv:2:[0-9]+: .*outside the skin conductance range.*ADC counts" "$E" "$TMP/counts.csv" --method highpass -o "$TMP/counts-out.csv"
[ ! -e "$TMP/counts-out.csv" ] || fail "a rejected recording left an output"
expect 65 "eda.csv:1: no onset \(BIDS\), onset_s or start_s column" "$E" "$P01/eda.csv" --events "$P01/eda.csv" --measures "$TMP/m.csv" -o "$TMP/bad.csv"
check "no output after bad events" test ! -e "$TMP/bad.csv"

# Usage and files.
expect 64 "--events \\(or --events-from\\) and --measures go together" "$E" "$P01/eda.csv" --events "$P01/events.csv"
expect 64 "" "$E" "$P01/eda.csv" --method ledalab
expect 64 "--tau1 must be below --tau2" "$E" "$P01/eda.csv" --tau1 3 --tau2 2
expect 66 "missing.csv" "$E" "$TMP/missing.csv"
expect 74 "" "$E" "$P01/eda.csv" --method highpass -o "$TMP/no/such/dir/out.csv"
# Lab files whose units or time differ: refused with the option that fixes them, and with
# it the same result as the clean file (the time stamps in ms: byte-identical output; the
# conductance in nS: the same tau and SCRs, values within the last printed digit).
"$PY" - "$REAL" "$TMP" <<'PYEOF'
import sys
rows = [r for r in open(sys.argv[1]).read().split("\n")[1:] if r]
out = sys.argv[2]
open(f"{out}/s.csv", "w").write("t_s,sc_uS\n" + "".join(f"{k / 100:.2f},{v}\n" for k, v in enumerate(rows)))
open(f"{out}/ms.csv", "w").write("t_s,sc_uS\n" + "".join(f"{k * 10},{v}\n" for k, v in enumerate(rows)))
open(f"{out}/ns.csv", "w").write("t_s,sc_uS\n" + "".join(f"{k / 100:.2f},{float(v) * 1000:.3f}\n" for k, v in enumerate(rows)))
PYEOF
expect 0 "" "$E" "$TMP/s.csv" -q -o "$TMP/s-out.csv" --report "$TMP/s-out.json"
expect 65 "ms.csv:3:1: t_s implies a sampling rate of 0.1 Hz.*--time-unit ms" "$E" "$TMP/ms.csv" -o "$TMP/x.csv"
expect 0 "" "$E" "$TMP/ms.csv" --time-unit ms -q -o "$TMP/ms-out.csv"
check "--time-unit ms gives the seconds file's output" cmp "$TMP/s-out.csv" "$TMP/ms-out.csv"
expect 65 "ns.csv:2:6: 'sc_uS' = 13196.868 is outside .*--sc-unit" "$E" "$TMP/ns.csv" -o "$TMP/x.csv"
expect 0 "" "$E" "$TMP/ns.csv" --sc-unit nS -q -o "$TMP/ns-out.csv" --report "$TMP/ns-out.json"
"$PY" - "$TMP/s-out.csv" "$TMP/ns-out.csv" "$TMP/s-out.json" "$TMP/ns-out.json" <<'PYEOF' || fail "--sc-unit nS gives the uS file's result"
import csv, json, sys
a, b = (list(csv.DictReader(open(p))) for p in sys.argv[1:3])
ja, jb = (json.load(open(p)) for p in sys.argv[3:5])
assert (ja["tau1_s"], ja["tau2_s"], len(ja["scrs"])) == (jb["tau1_s"], jb["tau2_s"], len(jb["scrs"]))
assert max(abs(float(x[k]) - float(y[k])) for x, y in zip(a, b) for k in ("sc_uS", "tonic_uS", "driver")) <= 1e-5
PYEOF
expect 64 "s.csv has a t_s column, which gives the rate: --rate is for files without one \(add --ignore-time" "$E" "$TMP/s.csv" --rate 100 -o "$TMP/x.csv"
expect 0 "" "$E" "$TMP/s.csv" --rate 100 --ignore-time -q -o "$TMP/i-out.csv"
check "--ignore-time with the file's own rate: the same output" cmp "$TMP/s-out.csv" "$TMP/i-out.csv"
expect 64 "--ignore-time needs --rate" "$E" "$TMP/s.csv" --ignore-time -o "$TMP/x.csv"
check "no output from the refused runs" test ! -e "$TMP/x.csv" -a ! -e "$TMP/y.csv"
# CSV variants a lab's software writes: TSV, semicolons with decimal commas, gzip of any
# (written here by Python's csv and gzip modules): the same output as the plain CSV.
"$PY" - "$TMP" <<'PYEOF'
import gzip, shutil, sys
out = sys.argv[1]
rows = [line.rstrip("\n").split(",") for line in open(f"{out}/s.csv")]
open(f"{out}/s.tsv", "w").write("".join("\t".join(r) + "\n" for r in rows))
open(f"{out}/semi.csv", "w").write("".join(";".join(c.replace(".", ",") for c in r) + "\n" for r in rows))
for name in ("s.csv", "s.tsv", "semi.csv"):
    with open(f"{out}/{name}", "rb") as f, gzip.open(f"{out}/{name}.gz", "wb") as g:
        shutil.copyfileobj(f, g)
PYEOF
for f in s.tsv semi.csv s.csv.gz s.tsv.gz semi.csv.gz; do
  expect 0 "" "$E" "$TMP/$f" -q -o "$TMP/v-out.csv"
  check "$f: the plain CSV's output" cmp "$TMP/s-out.csv" "$TMP/v-out.csv"
done
expect 0 "" bash -c "'$E' - -q < '$TMP/s.csv.gz'"
check "gzip on stdin" cmp "$TMP/s-out.csv" "$TMP/out"
head -c 20000 "$TMP/s.csv.gz" > "$TMP/cut.csv.gz"
expect 65 "cut.csv.gz: truncated gzip data" "$E" "$TMP/cut.csv.gz" -o "$TMP/x.csv"
check "nothing from the damaged file" test ! -e "$TMP/x.csv"
# BIDS events (TSV: onset, duration, trial_type and a column of the lab's own): labels
# from trial_type, the other columns carried into the measures; an event outside the
# recording is left out with a warning, the others measured.
printf 'onset\tduration\ttrial_type\tresponse_time\n10.24\t2\timage\t0.8\n49.57\t2\timage\tn/a\n900\t2\tlate\t1.1\n' > "$TMP/events.tsv"
expect 0 "event at 900 s \\(late\\) lies outside the recording: left out" "$E" "$REAL" --rate 100 \
  --events "$TMP/events.tsv" --measures "$TMP/bids.csv" -o /dev/null
"$PY" - "$TMP/bids.csv" <<'PYEOF' || fail "BIDS events: labels and columns"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert [(r["onset_s"], r["label"], r["duration"], r["response_time"]) for r in rows] == \
    [("10.24", "image", "2", "0.8"), ("49.57", "image", "2", "n/a")], rows
PYEOF
checks=$((checks + 1))
# Importers, each on a file written by hand from its format's specification: an Empatica E4
# EDA.csv (start in Unix s, rate, values) and a BIDS physio recording (headerless TSV, gzip,
# and its JSON sidecar): the same decomposition as the same samples in CSV.
"$PY" - "$REAL" "$TMP" <<'PYEOF'
import gzip, json, sys
values = [r for r in open(sys.argv[1]).read().split("\n")[1:] if r]
out = sys.argv[2]
open(f"{out}/EDA.csv", "w").write("1495437325.000000\n100.000000\n" + "".join(v + "\n" for v in values))
with gzip.open(f"{out}/sub-01_task-rest_physio.tsv.gz", "wt") as f:
    f.write("".join(f"{0.1 * k:.1f}\t{v}\n" for k, v in enumerate(values)))
json.dump({"SamplingFrequency": 100, "StartTime": -2.5, "Columns": ["cardiac", "EDA"]},
          open(f"{out}/sub-01_task-rest_physio.json", "w"))
open(f"{out}/plain.csv", "w").write("sc_uS\n" + "".join(v + "\n" for v in values))
PYEOF
expect 0 "" "$E" "$TMP/plain.csv" --rate 100 -q -o "$TMP/plain-out.csv"
same_decomposition() {  # same_decomposition A B: every column but t_s equal
  cmp <(cut -d, -f2- "$1") <(cut -d, -f2- "$2")
}
expect 0 "" "$E" "$TMP/EDA.csv" -q -o "$TMP/e4-out.csv"
check "E4: the CSV's decomposition" same_decomposition "$TMP/plain-out.csv" "$TMP/e4-out.csv"
check "E4: time from its start row" grep -q '^1495437325.01,' "$TMP/e4-out.csv"
expect 0 "" "$E" "$TMP/sub-01_task-rest_physio.tsv.gz" -q -o "$TMP/bids-out.csv"
check "BIDS: the CSV's decomposition (the EDA column)" same_decomposition "$TMP/plain-out.csv" "$TMP/bids-out.csv"
check "BIDS: time from StartTime" grep -q '^-2.49,' "$TMP/bids-out.csv"
expect 64 "states its own rate" "$E" "$TMP/EDA.csv" --rate 100 -o "$TMP/x.csv"
printf '13.1\n13.2\n13.3\n' > "$TMP/headerless.csv"  # two numbers first, but no E4 start or rate
expect 65 "headerless.csv: no t_s column: give the sampling rate with --rate" "$E" "$TMP/headerless.csv" -o "$TMP/x.csv"
expect 65 "sub-01_task-rest_physio.tsv.gz: no column 'Temp' \\(columns: cardiac, EDA; choose one with --column\\)" "$E" "$TMP/sub-01_task-rest_physio.tsv.gz" --column Temp -o "$TMP/x.csv"
rm "$TMP/sub-01_task-rest_physio.json"
expect 66 "sub-01_task-rest_physio.json: no such file" "$E" "$TMP/sub-01_task-rest_physio.tsv.gz" -o "$TMP/x.csv"
check "no output from the refused runs" test ! -e "$TMP/x.csv" -a ! -e "$TMP/y.csv"
# A plot of one's own recording: both real recordings (PNG, PDF) and the BIDS one.
printf 'onset\tduration\ttrial_type\n10.24\t2\timage\n49.57\t2\timage\n92.24\t2\timage\n129.84\t2\timage\n' > "$TMP/a-events.tsv"
expect 0 "" "$E" "$REAL" --rate 100 --events "$TMP/a-events.tsv" --measures "$TMP/a-m.csv" --plot "$TMP/A plot.png" -q -o /dev/null
expect 0 "" "$E" "$SRC/tests/data/eda/B_resting_100hz.csv" --rate 100 --plot "$TMP/B.pdf" -q -o /dev/null
"$PY" - "$REAL" "$TMP" <<'PYEOF'
import gzip, json, sys
values = [r for r in open(sys.argv[1]).read().split("\n")[1:] if r]
with gzip.open(f"{sys.argv[2]}/sub-02_physio.tsv.gz", "wt") as f:
    f.write("".join(v + "\n" for v in values))
json.dump({"SamplingFrequency": 100, "StartTime": 0, "Columns": ["gsr"]}, open(f"{sys.argv[2]}/sub-02_physio.json", "w"))
PYEOF
expect 0 "" "$E" "$TMP/sub-02_physio.tsv.gz" --plot "$TMP/bids.png" -q -o /dev/null
check "PNG files are PNG" bash -c "head -c 8 '$TMP/A plot.png' | od -An -c | grep -q 'P   N   G' && head -c 8 '$TMP/bids.png' | od -An -c | grep -q 'P   N   G'"
check "the PDF is a PDF" bash -c "head -c 5 '$TMP/B.pdf' | grep -q '%PDF-'"
check "no temporary file left beside the plots" test -z "$(ls "$TMP" | grep '\.tmp\.' || true)"
expect 64 "--plot: the file must end in .png or .pdf" "$E" "$REAL" --rate 100 --plot "$TMP/a.svg" -o "$TMP/x.csv"
# Real-world timing: time stamps with +-3 ms of jitter, and 3 dropped samples, are refused
# naming --resample; with --resample 100, at the same tau, the driver is the clean file's
# (r > 0.999; measured 0.999998 with the jitter, 0.9999999990 with 3 samples filled in). (The fitted tau is
# not compared: Ledalab's criterion is rough in tau, and 3 dropped samples of 15,000 move
# its optimum from (0.53, 2.06) to (0.21, 2.65) s.) A gap over --max-gap is refused.
"$PY" - "$REAL" "$TMP" <<'PYEOF'
import random, sys
values = [r for r in open(sys.argv[1]).read().split("\n")[1:] if r]
random.seed(4)
rows = [(k / 100 + random.uniform(-0.003, 0.003) if 0 < k < len(values) - 1 else k / 100, v) for k, v in enumerate(values)]
open(f"{sys.argv[2]}/jitter.csv", "w").write("t_s,sc_uS\n" + "".join(f"{t:.6f},{v}\n" for t, v in rows))
kept = [(k / 100, v) for k, v in enumerate(values) if k not in (5000, 7000, 7001)]
open(f"{sys.argv[2]}/dropped.csv", "w").write("t_s,sc_uS\n" + "".join(f"{t:.2f},{v}\n" for t, v in kept))
gap = [(k / 100, v) for k, v in enumerate(values) if not 7000 <= k < 7600]
open(f"{sys.argv[2]}/gap.csv", "w").write("t_s,sc_uS\n" + "".join(f"{t:.2f},{v}\n" for t, v in gap))
PYEOF
for f in jitter dropped; do
  expect 65 "$f.csv:[0-9]+:[0-9]+: t_s is not uniform.*--resample HZ" "$E" "$TMP/$f.csv" -o "$TMP/x.csv"
  at_tau=(--fixed-tau --tau1 0.544 --tau2 2.016)
  expect 0 "" "$E" "$TMP/$f.csv" --resample 100 "${at_tau[@]}" -q -o "$TMP/$f-out.csv"
  [ -e "$TMP/clean-at-tau.csv" ] || "$E" "$TMP/s.csv" "${at_tau[@]}" -q -o "$TMP/clean-at-tau.csv"
  "$PY" - "$TMP/clean-at-tau.csv" "$TMP/$f-out.csv" "$f" <<'PYEOF' || fail "$f: --resample gives the clean file's driver"
import csv, math, sys
a, b = ([float(r["driver"]) for r in csv.DictReader(open(p))] for p in sys.argv[1:3])
n = min(len(a), len(b))
a, b = a[:n], b[:n]
ma, mb = sum(a) / n, sum(b) / n
r = sum((x - ma) * (y - mb) for x, y in zip(a, b)) / math.sqrt(sum((x - ma) ** 2 for x in a) * sum((y - mb) ** 2 for y in b))
assert r > 0.999, (sys.argv[3], r)
PYEOF
  checks=$((checks + 1))
done
check "no output from the refused runs" test ! -e "$TMP/x.csv" -a ! -e "$TMP/y.csv"
# A gap over --max-gap splits the recording: each segment is decomposed on its own, exactly
# as the same samples alone; a segment under 10 s between two gaps is left out; an event
# in a gap is left out with a warning, the others measured in their segments, in order.
"$PY" - "$TMP" <<'PYEOF'
import csv, sys
rows = list(csv.DictReader(open(f"{sys.argv[1]}/gap.csv")))
def write(name, part):
    open(f"{sys.argv[1]}/{name}.csv", "w").write("t_s,sc_uS\n" + "".join(f"{r['t_s']},{r['sc_uS']}\n" for r in part))
write("first", [r for r in rows if float(r["t_s"]) < 71])
write("second", [r for r in rows if float(r["t_s"]) > 71])
write("islet", [r for r in rows if not 140 <= float(r["t_s"]) < 142])
open(f"{sys.argv[1]}/gap-events.csv", "w").write("onset_s,label\n20,a\n71,gap\n100,b\n30,c\n")
PYEOF
expect 0 "split into 2 segments at the gaps longer than --max-gap 1 s" "$E" "$TMP/gap.csv" --resample 100 --report "$TMP/gap.json" \
  --events "$TMP/gap-events.csv" --measures "$TMP/gap-m.csv" -o "$TMP/gap-out.csv"
grep -q "event at 71 s (gap) lies in no segment of the recording: left out" "$TMP/err" || fail "the event in the gap is named"
validate eda-report.schema.json "$TMP/gap.json"
for part in first second; do
  "$E" "$TMP/$part.csv" --resample 100 -q --report "$TMP/$part.json" -o "$TMP/$part-out.csv" || fail "$part alone"
done
"$PY" - "$TMP" <<'PYEOF' || fail "segments: each one's decomposition alone"
import csv, json, sys
d = sys.argv[1]
whole = list(csv.DictReader(open(f"{d}/gap-out.csv")))
parts = [list(csv.DictReader(open(f"{d}/{p}-out.csv"))) for p in ("first", "second")]
assert whole == parts[0] + parts[1], "the split output is the two segments' outputs joined"
report = json.load(open(f"{d}/gap.json"))
alone = [json.load(open(f"{d}/{p}.json")) for p in ("first", "second")]
segments = report["segments"]
assert [(s["start_s"], s["end_s"], s["samples"]) for s in segments] == [(0.0, 69.99, 7000), (76.0, 149.99, 7400)], segments
for s, a in zip(segments, alone):
    assert (s["tau1_s"], s["tau2_s"], s["scr_count"]) == (a["tau1_s"], a["tau2_s"], len(a["scrs"])), (s, a["tau1_s"])
assert (report["tau1_s"], report["tau2_s"]) == (alone[1]["tau1_s"], alone[1]["tau2_s"]), "tau: the longest segment's"
assert len(report["scrs"]) == len(alone[0]["scrs"]) + len(alone[1]["scrs"])
measures = list(csv.DictReader(open(f"{d}/gap-m.csv")))
assert [m["label"] for m in measures] == ["a", "b", "c"], measures
PYEOF
checks=$((checks + 1))
expect 0 "the segment from 142 to 149.99 s is shorter than the 60 s that cda needs: left out" \
  "$E" "$TMP/islet.csv" --resample 100 -o /dev/null
expect 0 "" "$E" "$TMP/gap.csv" --resample 100 --max-gap 7 -q -o "$TMP/bridged.csv"
check "--max-gap 7 bridges the 6 s gap: one grid" test "$(wc -l < "$TMP/bridged.csv")" -eq 15001
# EDF through libbiosig: a file written from the EDF specification by a test script gives
# the decomposition of its physical samples read from CSV, bit for bit; BDF and GDF written
# from it by biosig-tools' save2gdf (which requantises: within one 16-bit step, 6.1e-4 uS)
# read with the same channel, rate and length.
"$PY" "$SRC/tests/tools/write_edf.py" "$REAL" "$TMP/a.edf" "$TMP/a-phys.csv"
expect 0 "" "$E" "$TMP/a-phys.csv" --rate 100 -q -o "$TMP/phys-out.csv"
expect 0 "" "$E" "$TMP/a.edf" -q -o "$TMP/edf-out.csv"
check "EDF: the CSV's decomposition" same_decomposition "$TMP/phys-out.csv" "$TMP/edf-out.csv"
for f in bdf gdf; do
  save2gdf -f="${f^^}" "$TMP/a.edf" "$TMP/a.$f" > /dev/null 2>&1 || fail "save2gdf -f=${f^^}"
  expect 0 "" "$E" "$TMP/a.$f" -q -o "$TMP/$f-out.csv"
  "$PY" - "$TMP/edf-out.csv" "$TMP/$f-out.csv" <<'PYEOF' || fail "$f: the EDF's samples"
import csv, sys
a, b = (list(csv.DictReader(open(p))) for p in sys.argv[1:3])
assert len(a) == len(b) and a[1]["t_s"] == b[1]["t_s"] == "0.01", (len(a), len(b))
assert max(abs(float(x["sc_uS"]) - float(y["sc_uS"])) for x, y in zip(a, b)) <= 6.2e-4
PYEOF
  checks=$((checks + 1))
done
expect 65 "a.edf: no channel 'Temp' \\(channels: EDA, Resp; choose one with --column\\)" "$E" "$TMP/a.edf" --column Temp -o "$TMP/x.csv"
printf 'not an edf' > "$TMP/bad.edf"
expect 65 "bad.edf: shorter than an EDF header \(256 bytes\)" "$E" "$TMP/bad.edf" -o "$TMP/x.csv"
# An EDF file's header is checked before libbiosig opens it (libbiosig crashed on damaged
# ones): another format under the name, a truncated file, a field that is not a number.
head -c 1000 /dev/zero | tr '\0' 'x' >"$TMP/other.edf"
expect 65 "other.edf: not an EDF or BDF file" "$E" "$TMP/other.edf" -o "$TMP/x.csv"
head -c 5000 "$TMP/a.edf" >"$TMP/cut.edf"
expect 65 "cut.edf: the EDF header states [0-9]+ data records, the file holds 10 \(truncated\?\)" "$E" "$TMP/cut.edf" -o "$TMP/x.csv"
"$PY" -c "
import sys
b = bytearray(open(sys.argv[1], 'rb').read())
b[252:256] = b'x   '
open(sys.argv[2], 'wb').write(bytes(b))" "$TMP/a.edf" "$TMP/ns.edf"
expect 65 "ns.edf: EDF header: the number of signals 'x' is not an integer" "$E" "$TMP/ns.edf" -o "$TMP/x.csv"
# A valid EDF whose second transducer field names another format: libbiosig guesses that
# format from the string and crashes in fread (found by make fuzz); it reads in a child
# process, so the tool reports the file instead of dying with it.
"$PY" -c "
import sys
b = bytearray(open(sys.argv[1], 'rb').read())
field = 256 + 2 * 16 + 80  # the second signal's transducer
b[field:field + 19] = b'ALPHA-TRACE-MEDICAL'
open(sys.argv[2], 'wb').write(bytes(b))" "$TMP/a.edf" "$TMP/alpha.edf"
expect 65 "alpha.edf: (libbiosig failed on the file|not a recording libbiosig can read)" "$E" "$TMP/alpha.edf" -o "$TMP/x.csv"
check "no output from the refused runs" test ! -e "$TMP/x.csv" -a ! -e "$TMP/y.csv"
# A folder of 20 recordings in mixed formats and one damaged file: one summary table (one
# row per recording and event), every good recording decomposed, the damaged one reported
# and skipped.
mkdir -p "$TMP/lab"
"$PY" - "$REAL" "$TMP/lab" "$SRC/tests/tools" <<'PYEOF'
import gzip, json, shutil, sys
sys.path.insert(0, sys.argv[3])
import write_edf
values = [r for r in open(sys.argv[1]).read().split("\n")[1:] if r]
out = sys.argv[2]
rows = [(f"{k / 100:.2f}", v) for k, v in enumerate(values)]
for i in range(4):
    open(f"{out}/csv{i}.csv", "w").write("t_s,sc_uS\n" + "".join(f"{t},{v}\n" for t, v in rows))
for i in range(3):
    open(f"{out}/tsv{i}.tsv", "w").write("t_s\tsc_uS\n" + "".join(f"{t}\t{v}\n" for t, v in rows))
for i in range(3):
    with gzip.open(f"{out}/gz{i}.csv.gz", "wt") as f:
        f.write("t_s,sc_uS\n" + "".join(f"{t},{v}\n" for t, v in rows))
for i in range(2):
    open(f"{out}/semi{i}.csv", "w").write("t_s;sc_uS\n" + "".join(f"{t.replace('.', ',')};{v.replace('.', ',')}\n" for t, v in rows))
for i in range(2):
    open(f"{out}/e4_{i}.csv", "w").write("1495437325.0\n100.0\n" + "".join(v + "\n" for v in values))
    open(f"{out}/e4_{i}_events.csv", "w").write("onset_s,label\n1495437374.57,image\n")  # on E4's clock
for i in range(2):
    with gzip.open(f"{out}/sub-0{i}_physio.tsv.gz", "wt") as f:
        f.write("".join(v + "\n" for v in values))
    json.dump({"SamplingFrequency": 100, "StartTime": 0, "Columns": ["EDA"]}, open(f"{out}/sub-0{i}_physio.json", "w"))
    open(f"{out}/sub-0{i}_events.tsv", "w").write("onset\tduration\ttrial_type\n10.24\t2\timage\n129.84\t2\timage\n")
for i in range(4):
    write_edf.write(f"{out}/edf{i}.edf", 100, [float(v) for v in values])
open(f"{out}/damaged.csv", "w").write("t_s,sc_uS\n0,1\n0.01,oops\n")
PYEOF
printf 'onset_s,label\n49.57,image\n' > "$TMP/all-events.csv"
expect 65 "damaged.csv:3:6: .*oops.* \\(skipped\\)" "$E" --batch "$TMP/lab" --events "$TMP/all-events.csv" -o "$TMP/lab-out"
check "the last line: the counts" bash -c "tail -1 '$TMP/err' | grep -q 'lab: 1 of 21 recordings failed (the others are written; 20 decomposed, 4 skipped, 1 failed)'"
"$PY" - "$TMP/lab-out" <<'PYEOF' || fail "the folder's summary"
import csv, os, sys
rows = list(csv.DictReader(open(f"{sys.argv[1]}/summary.csv")))
skipped = [r for r in rows if r["status"].startswith("skipped: ")]
assert sorted(r["recording"] for r in skipped) == ["e4_0_events.csv", "e4_1_events.csv", "sub-00_events.tsv", "sub-01_events.tsv"], skipped
assert all(r["status"] == "skipped: an events file" for r in skipped)
rows = [r for r in rows if r not in skipped]
names = sorted({r["recording"] for r in rows})
assert len(names) == 21, names
bad = [r for r in rows if r["recording"] == "damaged"]
assert len(bad) == 1 and bad[0]["status"].startswith("failed: ") and "oops" in bad[0]["status"], bad
assert bad[0]["method"] == "" and bad[0]["tau1_s"] == "", bad
good = [r for r in rows if r["recording"] != "damaged"]
assert all(r["status"] == "ok" for r in good)
# BIDS recordings with their own two events, the others with the folder's one.
assert sum(r["recording"].startswith("sub-") for r in good) == 4
assert len(good) == 4 + 18
for n in names:
    if n != "damaged":
        assert os.path.exists(f"{sys.argv[1]}/{n}.csv") and os.path.exists(f"{sys.argv[1]}/{n}.json"), n
# The same samples in CSV, TSV, gzip, semicolons, E4 and BIDS: the same decomposition.
taus = {(r["tau1_s"], r["tau2_s"]) for r in good if not r["recording"].startswith("edf")}
assert len(taus) == 1, taus
PYEOF
checks=$((checks + 1))
expect 64 "--batch needs -o OUTDIR" "$E" --batch "$TMP/lab"
# A plot of every recording of a folder: --plots beside each report (none for the damaged one).
mkdir -p "$TMP/lab2" && cp "$TMP/lab/tsv0.tsv" "$TMP/lab/edf0.edf" "$TMP/lab/damaged.csv" "$TMP/lab2/"
expect 65 "damaged.csv" "$E" --batch "$TMP/lab2" --plots png -o "$TMP/lab2-out"
check "a PNG per recording" bash -c "head -c 8 '$TMP/lab2-out/tsv0.png' | od -An -c | grep -q 'P   N   G' && head -c 8 '$TMP/lab2-out/edf0.png' | od -An -c | grep -q 'P   N   G' && test ! -e '$TMP/lab2-out/damaged.png'"
expect 64 "--plots goes with --batch" "$E" "$REAL" --rate 100 --plots png -o "$TMP/x.csv"
# XDF through libxdf: a file written from the XDF specification by a test script (a marker
# stream, then a 2-channel GSR stream with a clock offset): the decomposition of its EDA
# channel's stored float32 samples in CSV, bit for bit, time from its first stamp with the
# offset applied, and nothing of libxdf's own messages on stdout.
"$PY" "$SRC/tests/tools/write_xdf.py" "$REAL" "$TMP/a.xdf" > "$TMP/xdf-values.csv"
expect 0 "" "$E" "$TMP/xdf-values.csv" --rate 100 -q -o "$TMP/xdf-values-out.csv"
expect 0 "" "$E" "$TMP/a.xdf" -q
check "XDF: only the data on stdout" test "$(head -1 "$TMP/out")" = "t_s,sc_uS,tonic_uS,phasic_uS,driver"
check "XDF: the CSV's decomposition" same_decomposition "$TMP/xdf-values-out.csv" "$TMP/out"
check "XDF: time from the first stamp, the clock offset applied" grep -q '^5000.25,' "$TMP/out"
expect 65 "a.xdf: no stream 'ECG' \\(streams: Markers \\(Markers\\), Shimmer \\(GSR\\); choose one with --stream\\)" \
  "$E" "$TMP/a.xdf" --stream ECG -o "$TMP/x.csv"
expect 65 "a.xdf: stream 'Shimmer' has no channel 'temp'" "$E" "$TMP/a.xdf" --column temp -o "$TMP/x.csv"
# Its marker stream as the events, on the recording's clock: the marker at 5010.24 s (its
# stream has no clock offset) is 9.99 s after the EDA's first sample (5000 s + 0.25 s).
expect 0 "" "$E" "$TMP/a.xdf" --events-from Markers --measures "$TMP/xdf-m.csv" -q -o /dev/null
check "XDF markers as events" "$PY" -c 'import csv, sys; m = list(csv.DictReader(open(sys.argv[1]))); assert [(r["onset_s"], r["label"]) for r in m] == [("5010.24", "image")], m' "$TMP/xdf-m.csv"
expect 65 "a.xdf: no marker stream 'Triggers' \(streams: Markers \(Markers\), Shimmer \(GSR\); choose one with --events-from\)" "$E" "$TMP/a.xdf" --events-from Triggers --measures "$TMP/x.csv" -o "$TMP/y.csv"
check "no output from the refused runs" test ! -e "$TMP/x.csv" -a ! -e "$TMP/y.csv"
# cvx on a long recording at a lab's rate: two simulated 1000 Hz sessions joined end to end
# (1228 s, a step in the conductance at the join). Rounding stops the QP one iteration short
# of this tool's own stopping test; the point meets cvxopt's, as cvxEDA would accept it.
"$BIN/vr-simulate" --subjects 2 --rate 1000 --quiet -o "$TMP/khz"
"$PY" - "$TMP/khz" <<'PYEOF'
import sys
d = sys.argv[1]
rows = [open(f"{d}/{p}/eda.csv").read().splitlines()[1:] for p in ("P01", "P02")]
open(f"{d}/joined.csv", "w").write("sc_uS\n" + "\n".join(r.split(",")[1] for r in rows[0] + rows[1]) + "\n")
PYEOF
expect 0 "cvx: tau 0.7, 2 s" "$E" "$TMP/khz/joined.csv" --rate 1000 --method cvx --report "$TMP/khz/r.json" -o /dev/null
validate eda-report.schema.json "$TMP/khz/r.json"
# Units from the files' own metadata. The same recording in uS, nS, mS, Ohm and kOhm: as CSV
# with --sc-unit, the same decomposition as in uS (to the 1e-5 uS of the output's rounding);
# as BIDS with its sidecar's Units (a column's description, or a top-level list), and as EDF
# with the channel's physical dimension, read without the option, the bytes of the CSV
# read with it. A unit that is no conductance (an EEG channel's) is refused by name; the
# option overrides it with a warning. A recording in mS read as uS asks for --sc-unit.
mkdir -p "$TMP/units"
"$PY" - "$REAL" "$TMP/units" <<'PYEOF'
import gzip, json, sys
values = [float(r) for r in open(sys.argv[1]).read().split("\n")[1:] if r][:6000]
out = sys.argv[2]
to = {"uS": lambda v: v, "nS": lambda v: v * 1e3, "mS": lambda v: v * 1e-3,
      "Ohm": lambda v: 1e6 / v, "kOhm": lambda v: 1e3 / v}
for unit, f in to.items():
    rows = [repr(f(v)) for v in values]
    open(f"{out}/{unit}.csv", "w").write("t_s,sc_uS\n" + "".join(f"{k / 100:.2f},{r}\n" for k, r in enumerate(rows)))
    open(f"{out}/{unit}-column.csv", "w").write("sc\n" + "".join(r + "\n" for r in rows))
    with gzip.open(f"{out}/sub-{unit}_physio.tsv.gz", "wt") as g:
        g.write("".join(f"0.5\t{r}\n" for r in rows))
    sidecar = {"SamplingFrequency": 100, "StartTime": 0, "Columns": ["cardiac", "EDA"]}
    if unit == "nS":
        sidecar["Units"] = ["mV", unit]
    else:
        sidecar["EDA"] = {"Units": unit, "Description": "skin conductance"}
    json.dump(sidecar, open(f"{out}/sub-{unit}_physio.json", "w"))
PYEOF
expect 0 "" "$E" "$TMP/units/uS.csv" -q -o "$TMP/units/uS-out.csv" --report "$TMP/units/uS-out.json"
for unit in nS mS Ohm kOhm; do
  expect 0 "" "$E" "$TMP/units/$unit.csv" --sc-unit "$unit" -q -o "$TMP/units/$unit-out.csv" --report "$TMP/units/$unit-out.json"
  "$PY" - "$TMP/units/uS-out" "$TMP/units/$unit-out" "$unit" <<'PYEOF' || fail "--sc-unit $unit: not the uS recording's decomposition"
import csv, json, sys
a, b = (list(csv.DictReader(open(p + ".csv"))) for p in sys.argv[1:3])
ja, jb = (json.load(open(p + ".json")) for p in sys.argv[1:3])
assert (ja["tau1_s"], ja["tau2_s"], len(ja["scrs"])) == (jb["tau1_s"], jb["tau2_s"], len(jb["scrs"]))
assert max(abs(float(x[k]) - float(y[k])) for x, y in zip(a, b) for k in ("sc_uS", "tonic_uS", "driver")) <= 1e-5
assert jb["input_unit"] == {"unit": sys.argv[3], "source": "the option"}, jb["input_unit"]
PYEOF
  checks=$((checks + 1))
  expect 0 "" "$E" "$TMP/units/sub-${unit}_physio.tsv.gz" -q -o "$TMP/units/bids-$unit-out.csv"
  check "BIDS Units $unit: the CSV's decomposition" same_decomposition "$TMP/units/$unit-out.csv" "$TMP/units/bids-$unit-out.csv"
done
expect 0 "" "$E" "$TMP/units/sub-kOhm_physio.tsv.gz" -q -o /dev/null --report "$TMP/units/bids-kOhm.json"
check "the report says which unit and why" "$PY" -c 'import json, sys; assert json.load(open(sys.argv[1]))["input_unit"] == {"unit": "kOhm", "source": "the sidecar'"'"'s /EDA/Units"}' "$TMP/units/bids-kOhm.json"
validate eda-report.schema.json "$TMP/units/bids-kOhm.json"
for spec in "kOhm 200" "nS 40000"; do
  read -r unit physmax <<<"$spec"
  "$PY" "$SRC/tests/tools/write_edf.py" "$TMP/units/$unit-column.csv" "$TMP/units/$unit.edf" "$TMP/units/$unit-phys.csv" "$unit" "$physmax"
  expect 0 "" "$E" "$TMP/units/$unit-phys.csv" --rate 100 --sc-unit "$unit" -q -o "$TMP/units/$unit-phys-out.csv"
  expect 0 "" "$E" "$TMP/units/$unit.edf" -q -o "$TMP/units/$unit-edf-out.csv"
  check "EDF in $unit: its physical dimension read" same_decomposition "$TMP/units/$unit-phys-out.csv" "$TMP/units/$unit-edf-out.csv"
done
"$PY" "$SRC/tests/tools/write_edf.py" "$TMP/units/uS-column.csv" "$TMP/units/uV.edf" "$TMP/units/uV-phys.csv" uV 40
expect 65 "uV.edf: the channel's physical dimension is 'uV', neither a conductance nor a resistance: not skin conductance \(choose the channel with --column, or state its unit with --sc-unit\)" "$E" "$TMP/units/uV.edf" -o "$TMP/x.csv"
expect 0 "the channel's physical dimension is 'uV'; read as uS, as --sc-unit says" "$E" "$TMP/units/uV.edf" --sc-unit uS -o /dev/null
"$PY" "$SRC/tests/tools/write_xdf.py" "$TMP/units/uS-column.csv" "$TMP/units/eeg.xdf" microvolts > /dev/null
expect 65 "eeg.xdf: the unit of stream 'Shimmer' \(type 'GSR'\) is 'microvolts', neither a conductance" "$E" "$TMP/units/eeg.xdf" -o "$TMP/x.csv"
"$PY" "$SRC/tests/tools/write_xdf.py" "$TMP/units/uS-column.csv" "$TMP/units/eeg-type.xdf" "" EEG > /dev/null
expect 65 "eeg-type.xdf: stream 'Shimmer' is of type 'EEG', not skin conductance \(choose another with --stream, or state its unit with --sc-unit\)" "$E" "$TMP/units/eeg-type.xdf" --stream Shimmer -o "$TMP/x.csv"
expect 0 "" "$E" "$TMP/units/eeg-type.xdf" --stream Shimmer --sc-unit uS -q -o /dev/null
expect 65 "mS.csv:2:6: 6000 of 6000 samples, read as uS \(the name of column 'sc_uS'\), are below 0.05 uS, the least of skin \(values in mS or S\? say so with --sc-unit\)" "$E" "$TMP/units/mS.csv" -o "$TMP/x.csv"
printf 't_s,sc_uS\n0,10\n0.01,0\n0.02,11\n' > "$TMP/units/zero.csv"
expect 65 "zero.csv:3:6: 'sc_uS' = 0 is not a resistance \(in kOhm, it must be positive\)" "$E" "$TMP/units/zero.csv" --sc-unit kOhm -o "$TMP/x.csv"
expect 64 "" "$E" "$TMP/units/uS.csv" --sc-unit volts -o "$TMP/x.csv"
check "no output from the refused runs" test ! -e "$TMP/x.csv" -a ! -e "$TMP/y.csv"
# Plausibility on every run: time constants within 20% of each other are named with the
# options to look at, in the log and in the report (spelled as the tool's options); the
# summary line says the rate, span, channel and unit.
expect 0 "uS.csv: tau1 0.7 s and tau2 0.8 s are within 20% of each other.*look at --tau1 and --tau2" "$E" "$TMP/units/uS.csv" --fixed-tau --tau1 0.7 --tau2 0.8 -o /dev/null --report "$TMP/units/close.json"
check "the report's warnings, spelled" "$PY" -c 'import json, sys; w = json.load(open(sys.argv[1]))["warnings"]; assert any("--tau1" in x for x in w) and not any("\x01" in x for x in w), w' "$TMP/units/close.json"
expect 0 "cda: tau .* SCRs \([0-9.]+ per minute\); 59.99 s at 100 Hz, csv channel 'sc_uS' in kOhm" "$E" "$TMP/units/kOhm.csv" --sc-unit kOhm -o /dev/null --report "$TMP/units/k.json"
check "the report's recording" "$PY" -c 'import json, sys; r = json.load(open(sys.argv[1]))["recording"]; assert r == {"file": r["file"], "format": "csv", "channel": "sc_uS", "start_s": 0, "duration_s": 59.99} and r["file"].endswith("kOhm.csv"), r' "$TMP/units/k.json"
# Text exports as lab software writes them, each the decomposition of the same samples
# from the plain CSV: Ledalab's text type 1 (no header, time and conductance, tab, 16 Hz
# written as 0.0625 s steps), a BioTrace-style export (a separator after the last field, a
# units row, "Skin Conductance"), a semicolon file with decimal commas whose columns are
# Time and GSR, and columns chosen by number.
mkdir -p "$TMP/text"
"$PY" - "$TMP/units/uS.csv" "$TMP/text" <<'PYEOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
out = sys.argv[2]
sc = [r["sc_uS"] for r in rows]
open(f"{out}/plain16.csv", "w").write("t_s,sc_uS\n" + "".join(f"{k * 0.0625},{v}\n" for k, v in enumerate(sc)))
open(f"{out}/ledalab1.txt", "w").write("".join(f"{k * 0.0625}\t{v}\n" for k, v in enumerate(sc)))
open(f"{out}/ledalab3.txt", "w").write("".join(f"0\t{v}\t{k * 0.0625}\n" for k, v in enumerate(sc)))
open(f"{out}/biotrace.txt", "w").write("Time\tHR\tSkin Conductance\t\n[s]\t[bpm]\t[\u00b5S]\t\n" +
    "".join(f"{k * 0.0625}\t70\t{v}\t\n" for k, v in enumerate(sc)))
open(f"{out}/semicolon.csv", "w").write("Time;GSR\n" + "".join(f"{k * 0.0625};{v.replace('.', ',')}\n" for k, v in enumerate(sc)))
open(f"{out}/index.csv", "w").write("t_s,EDA\n" + "".join(f"{k},{v}\n" for k, v in enumerate(sc[:200])))
PYEOF
expect 0 "" "$E" "$TMP/text/plain16.csv" -q -o "$TMP/text/plain16-out.csv" --report "$TMP/text/plain16.json"
check "CDA's analysis rate as used: 16 Hz, not the 25 Hz setting" "$PY" -c 'import json, sys; assert json.load(open(sys.argv[1]))["options"]["analysis_rate_hz"] == 16' "$TMP/text/plain16.json"
expect 0 "ledalab1.txt: read as Ledalab's text type 1: time in column 1, conductance in 2" "$E" "$TMP/text/ledalab1.txt" -o "$TMP/text/ledalab1-out.csv"
check "Ledalab's text type 1: the CSV's decomposition" cmp "$TMP/text/plain16-out.csv" "$TMP/text/ledalab1-out.csv"
expect 0 "" "$E" "$TMP/text/ledalab3.txt" --no-header --column 2 --time-column 3 -q -o "$TMP/text/ledalab3-out.csv"
check "columns by number: the CSV's decomposition" cmp "$TMP/text/plain16-out.csv" "$TMP/text/ledalab3-out.csv"
expect 0 "biotrace.txt: line 2 is a row of units" "$E" "$TMP/text/biotrace.txt" -o "$TMP/text/biotrace-out.csv" --report "$TMP/text/biotrace.json"
check "a units row and trailing tabs: the CSV's decomposition" cmp "$TMP/text/plain16-out.csv" "$TMP/text/biotrace-out.csv"
check "the units row's unit" "$PY" -c 'import json, sys; assert json.load(open(sys.argv[1]))["input_unit"] == {"unit": "uS", "source": "the units row"}' "$TMP/text/biotrace.json"
expect 0 "semicolon.csv: 'GSR' is the conductance column" "$E" "$TMP/text/semicolon.csv" -o "$TMP/text/semicolon-out.csv"
check "Time;GSR with decimal commas: the CSV's decomposition" cmp "$TMP/text/plain16-out.csv" "$TMP/text/semicolon-out.csv"
expect 65 "biotrace.txt:1: no column 'Temp' \(columns: Time,HR,Skin Conductance; choose one with --column, by name or number\)" "$E" "$TMP/text/biotrace.txt" --column Temp -o "$TMP/x.csv"
expect 65 "biotrace.txt:1: no time column 'Zeit' \(columns: Time,HR,Skin Conductance; choose one with --time-column" "$E" "$TMP/text/biotrace.txt" --time-column Zeit -o "$TMP/x.csv"
printf 'a,b\n1,2\n3,4\n' > "$TMP/text/none.csv"
expect 65 "none.csv:1: no column 'sc_uS' or other saying skin conductance \(columns: a,b; choose one" "$E" "$TMP/text/none.csv" -o "$TMP/x.csv"
expect 0 "index.csv:2:1: t_s counts 0, 1, 2, ...: a sample index\? \(read as 1 Hz; else give the rate with --rate and --ignore-time\)" "$E" "$TMP/text/index.csv" -o /dev/null
check "no output from the refused runs" test ! -e "$TMP/x.csv" -a ! -e "$TMP/y.csv"
# A study as labs keep it: a BIDS tree (two subjects, two sessions each, with
# participants.tsv at its root) and Empatica E4 session folders (EDA.csv beside ACC, TEMP
# and tags), a damaged recording: every recording found at any depth and written under its
# own folders, the other files skipped with the reason, the summary listing all, exit 65
# with the counts.
mkdir -p "$TMP/study"
"$PY" - "$TMP/units/uS-column.csv" "$TMP/study" <<'PYEOF'
import gzip, json, os, sys
values = [r for r in open(sys.argv[1]).read().split("\n")[1:] if r]
root = sys.argv[2]
open(f"{root}/participants.tsv", "w").write("participant_id\tage\nsub-01\t30\nsub-02\t31\n")
for sub in ("01", "02"):
    for ses in ("1", "2"):
        d = f"{root}/bids/sub-{sub}/ses-{ses}/beh"
        os.makedirs(d)
        stem = f"{d}/sub-{sub}_ses-{ses}_task-flight"
        with gzip.open(f"{stem}_physio.tsv.gz", "wt") as f:
            f.write("".join(v + "\n" for v in values))
        json.dump({"SamplingFrequency": 100, "StartTime": 0, "Columns": ["EDA"], "EDA": {"Units": "uS"}},
                  open(f"{stem}_physio.json", "w"))
for session in ("e4-a", "e4-b"):
    d = f"{root}/{session}"
    os.makedirs(d)
    open(f"{d}/EDA.csv", "w").write("1495437325.0\n100.0\n" + "".join(v + "\n" for v in values))
    open(f"{d}/TEMP.csv", "w").write("1495437325.0\n4.0\n" + "33.1\n" * 400)
    open(f"{d}/ACC.csv", "w").write("1495437325.0,1495437325.0,1495437325.0\n32.0,32.0,32.0\n" + "1,2,3\n" * 400)
    open(f"{d}/tags.csv", "w").write("1495437330.5\n")
open(f"{root}/e4-b/broken.csv", "w").write("t_s,sc_uS\n0,1\n0.01,x\n")
PYEOF
expect 65 "study: 1 of 7 recordings failed \(the others are written; 6 decomposed, 7 skipped, 1 failed\)" "$E" --batch "$TMP/study" -o "$TMP/study-out"
check "no warning names its file twice" bash -c "! grep -q 'broken.csv: [^ ]*broken.csv' '$TMP/err'"
"$PY" - "$TMP/study-out" <<'PYEOF' || fail "the study's outputs and summary"
import csv, os, sys
out = sys.argv[1]
rows = {r["recording"]: r for r in csv.DictReader(open(f"{out}/summary.csv"))}
bids = [f"bids/sub-{s}/ses-{e}/beh/sub-{s}_ses-{e}_task-flight_physio" for s in ("01", "02") for e in ("1", "2")]
for name in bids + ["e4-a/EDA", "e4-b/EDA"]:
    assert rows[name]["status"] == "ok", (name, rows.get(name))
    assert os.path.exists(f"{out}/{name}.csv") and os.path.exists(f"{out}/{name}.json"), name
assert rows["e4-b/broken"]["status"].startswith("failed: ") and not os.path.exists(f"{out}/e4-b/broken.csv")
skipped = {k: v["status"] for k, v in rows.items() if v["status"].startswith("skipped")}
assert skipped["participants.tsv"] == "skipped: a table, not a recording", skipped
for s in ("e4-a", "e4-b"):
    for f in ("TEMP.csv", "ACC.csv", "tags.csv"):
        assert skipped[f"{s}/{f}"] == "skipped: another signal of an E4 session", skipped
assert len(skipped) == 7, skipped
# The same samples everywhere: one decomposition.
assert len({(r["tau1_s"], r["tau2_s"], r["scr_count"]) for r in rows.values() if r["status"] == "ok"}) == 1
PYEOF
checks=$((checks + 1))
check "nothing written beside the inputs" bash -c "test -z \"\$(find '$TMP/study' -newer '$TMP/study-out/summary.csv' -type f)\" && ! find '$TMP/study' -name '*.json' -path '*e4*' | grep -q ."
# Events inside recordings and on their clocks: the marker column of Ledalab's text type 1
# (--events-from 3) gives the measures of the same events from an events file; E4's
# tags.csv (Unix times) measures an E4 recording; events that all miss the recording
# (relative times against E4's Unix clock) are an error, not an empty file.
"$PY" - "$TMP/text/plain16.csv" "$TMP/text" <<'PYEOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
out = sys.argv[2]
marks = {160: "image", 480: "sound"}  # 10 s and 30 s at 16 Hz
open(f"{out}/marked.txt", "w").write("".join(f"{r['t_s']}\t{r['sc_uS']}\t{marks.get(k, '0')}\n" for k, r in enumerate(rows)))
open(f"{out}/marks.csv", "w").write("onset_s,label\n10,image\n30,sound\n")
open(f"{out}/EDA.csv", "w").write("1495437325.0\n16.0\n" + "".join(r["sc_uS"] + "\n" for r in rows))
open(f"{out}/tags.csv", "w").write("1495437335.0\n1495437355.0\n")
PYEOF
expect 0 "" "$E" "$TMP/text/plain16.csv" --events "$TMP/text/marks.csv" --measures "$TMP/text/file-m.csv" -q -o /dev/null
expect 0 "" "$E" "$TMP/text/marked.txt" --events-from 3 --measures "$TMP/text/marked-m.csv" -q -o /dev/null
check "a marker column: the events file's measures" cmp "$TMP/text/file-m.csv" "$TMP/text/marked-m.csv"
expect 0 "" "$E" "$TMP/text/EDA.csv" --events "$TMP/text/tags.csv" --measures "$TMP/text/e4-m.csv" -q -o /dev/null
"$PY" - "$TMP/text/file-m.csv" "$TMP/text/e4-m.csv" <<'PYEOF' || fail "E4 tags: the same windows on the Unix clock"
import csv, sys
a, b = (list(csv.DictReader(open(p))) for p in sys.argv[1:])
assert len(a) == len(b) == 2 and [float(r["onset_s"]) for r in b] == [1495437335.0, 1495437355.0], b
assert [r["scr_count"] for r in a] == [r["scr_count"] for r in b] and [r["iscr_uS"] for r in a] == [r["iscr_uS"] for r in b]
PYEOF
checks=$((checks + 1))
expect 65 "EDA.csv: every one of the 2 events lies outside the recording: its time runs from 1495437325 to 1495437700 s, the events' from 10 to 30 s" "$E" "$TMP/text/EDA.csv" --events "$TMP/text/marks.csv" --measures "$TMP/x.csv" -o "$TMP/y.csv"
expect 65 "marked.txt: no marker column 'Events' \(columns: t_s, 2, 3; choose one with --events-from\)" "$E" "$TMP/text/marked.txt" --events-from Events --measures "$TMP/x.csv" -o "$TMP/y.csv"
expect 64 "not both" "$E" "$TMP/text/marked.txt" --events-from 3 --events "$TMP/text/marks.csv" --measures "$TMP/x.csv" -o "$TMP/y.csv"
check "no output from the refused runs" test ! -e "$TMP/x.csv" -a ! -e "$TMP/y.csv"
# Artefacts (Kleckner et al.'s rules): recording A with a dropout to 0 for 2 s, a spike of
# 3 uS in 0.25 s and a step of 3 uS held for 10 s injected. Every artefact is found and
# the flagged time is no more than theirs with the rules' margins (5 s and half the 0.25 s
# slope span either side); repaired, the SCRs of 0.05 uS or more outside the artefacts and
# the mean tonic there are within 10% of the clean recording's, where the same recording
# decomposed as it is (--artefacts off) loses more than half of those SCRs. On the clean
# recording nothing is flagged and the output is --artefacts off's, byte for byte.
mkdir -p "$TMP/art"
"$PY" - "$REAL" "$TMP/art" <<'PYEOF'
import sys
rows = [float(r) for r in open(sys.argv[1]).read().split("\n")[1:] if r]
x = list(rows)
for i in range(3000, 3200): x[i] = 0.0                       # dropout, 30 to 32 s
for k in range(25): x[7000 + k] += 3.0 * (1 - abs(k - 12) / 12.5)  # spike at 70 s
for i in range(10000, 11000): x[i] += 3.0                    # step, 100 to 110 s
for name, v in (("clean", rows), ("dirty", x)):
    open(f"{sys.argv[2]}/{name}.csv", "w").write("t_s,sc_uS\n" + "".join(f"{k / 100:.2f},{s!r}\n" for k, s in enumerate(v)))
PYEOF
expect 0 "" "$E" "$TMP/art/clean.csv" -q -o "$TMP/art/clean-out.csv" --report "$TMP/art/clean.json"
expect 0 "" "$E" "$TMP/art/clean.csv" --artefacts off -q -o "$TMP/art/clean-off.csv"
check "clean: the output of --artefacts off" cmp "$TMP/art/clean-out.csv" "$TMP/art/clean-off.csv"
expect 0 "dirty.csv: 3 artefacts, [0-9.]+ s of 149.99 s \(the first at 24.87 s: below 0.05 uS; faster than 10 uS/s\), interpolated across" "$E" "$TMP/art/dirty.csv" -o "$TMP/art/dirty-out.csv" --report "$TMP/art/dirty.json"
validate eda-report.schema.json "$TMP/art/dirty.json"
expect 0 "" "$E" "$TMP/art/dirty.csv" --artefacts off -q -o "$TMP/art/dirty-off.csv" --report "$TMP/art/dirty-off.json"
expect 0 "flagged, decomposed as they are" "$E" "$TMP/art/dirty.csv" --artefacts flag -o "$TMP/art/dirty-flag.csv" --report "$TMP/art/dirty-flag.json"
"$PY" - "$TMP/art" <<'PYEOF' || fail "artefacts: detection and repair"
import csv, json, sys
d = sys.argv[1]
load = lambda n: json.load(open(f"{d}/{n}.json"))
clean, dirty, off, flag = load("clean"), load("dirty"), load("dirty-off"), load("dirty-flag")
assert clean["artefacts"]["intervals"] == [] and off["artefacts"]["handling"] == "off"
iv = dirty["artefacts"]["intervals"]
assert flag["artefacts"]["intervals"] == iv
injected = [(30.0, 31.99), (70.0, 70.24), (100.0, 109.99)]
for a, b in injected:  # recall: each inside one flagged interval
    assert any(i["start_s"] <= a and b <= i["end_s"] for i in iv), (a, b, iv)
most = sum(b - a + 2 * (5.0 + 0.125) + 0.02 for a, b in injected)  # precision
assert dirty["artefacts"]["flagged_s"] <= most, (dirty["artefacts"]["flagged_s"], most)
outside = lambda t: not any(i["start_s"] <= t <= i["end_s"] for i in iv)
scrs = lambda j: sum(1 for s in j["scrs"] if s["amplitude_uS"] >= 0.05 and outside(s["peak_s"]))
def tonic(name):
    v = [float(r["tonic_uS"]) for r in csv.DictReader(open(f"{d}/{name}.csv")) if outside(float(r["t_s"]))]
    return sum(v) / len(v)
assert abs(scrs(dirty) - scrs(clean)) <= 0.1 * scrs(clean), (scrs(dirty), scrs(clean))
assert abs(tonic("dirty-out") - tonic("clean-out")) <= 0.1 * tonic("clean-out")
assert scrs(off) < 0.5 * scrs(clean), (scrs(off), scrs(clean))  # the control: without repair
# Left out: SCRs inside the artefacts (none of the listed ones is inside one).
assert dirty["artefacts"]["scrs_left_out"] > 0 and all(outside(s["peak_s"]) for s in dirty["scrs"])
# flag: the samples decomposed as they are; repair: the dropout interpolated.
f, r = (list(csv.DictReader(open(f"{d}/{n}.csv"))) for n in ("dirty-flag", "dirty-out"))
assert float(f[3100]["sc_uS"]) == 0.0 and float(r[3100]["sc_uS"]) > 1.0
PYEOF
checks=$((checks + 1))
printf 'onset_s,label\n30.5,in\n50,out\n' > "$TMP/art/events.csv"
expect 0 "the window of the event at 30.5 s \(in\) meets an artefact: left out" "$E" "$TMP/art/dirty.csv" --events "$TMP/art/events.csv" --measures "$TMP/art/m.csv" -o /dev/null --report "$TMP/art/ev.json"
check "an event in an artefact left out and counted" "$PY" -c 'import csv, json, sys; m = list(csv.DictReader(open(sys.argv[1]))); assert [r["label"] for r in m] == ["out"] and json.load(open(sys.argv[2]))["artefacts"]["events_left_out"] == 1' "$TMP/art/m.csv" "$TMP/art/ev.json"
# BioTrace+ / NeXus raw exports, written as Ledalab's importer reads them (14 lines before
# the samples, the rate on line 9, the labels on line 12, a tab after every field, two
# footer lines), in English and German: the decomposition of the same samples from CSV,
# and the Events column as the marker column.
"$PY" - "$TMP/units/uS.csv" "$TMP/text" <<'PYEOF'
import csv, sys
sc = [r["sc_uS"] for r in csv.DictReader(open(sys.argv[1]))]
out = sys.argv[2]
open(f"{out}/plain32.csv", "w").write("t_s,sc_uS\n" + "".join(f"{k / 32},{v}\n" for k, v in enumerate(sc)))
for lang, first, rate in (("en", "RAW Data export file (tab separated)", "Output rate:\t32\tSamples/sec."),
                          ("de", "Unbearbeiteter Daten-Export (tab separat)", "Ausgabegeschwindigkeit:\t32\tSamples/sek.")):
    head = [first, "", "Client:\tX", "Session:\t1", "Date:\t01.01.2020", "Time:\t10:00:00", "", "", rate,
            "", "", "TIME\tSensor-A:SC/GSR\tSensor-B:BVP\tEvents\t", "", ""]
    rows = [f"{k}\t{v}\t0.5\t{1 if k == 320 else 0}\t" for k, v in enumerate(sc)]
    open(f"{out}/biotrace-{lang}.txt", "w").write("\n".join(head + rows + ["", "End of data"]) + "\n")
PYEOF
expect 0 "" "$E" "$TMP/text/plain32.csv" -q -o "$TMP/text/plain32-out.csv"
for lang in en de; do
  expect 0 "biotrace channel 'Sensor-A:SC/GSR'" "$E" "$TMP/text/biotrace-$lang.txt" -o "$TMP/text/biotrace-$lang-out.csv"
  check "BioTrace ($lang): the CSV's decomposition" cmp "$TMP/text/plain32-out.csv" "$TMP/text/biotrace-$lang-out.csv"
done
expect 0 "" "$E" "$TMP/text/biotrace-en.txt" --events-from Events --measures "$TMP/text/bt-m.csv" -q -o /dev/null
check "BioTrace's Events column: one event at 10 s" "$PY" -c 'import csv, sys; m = list(csv.DictReader(open(sys.argv[1]))); assert [float(r["onset_s"]) for r in m] == [10.0], m' "$TMP/text/bt-m.csv"
head -12 "$TMP/text/biotrace-en.txt" > "$TMP/text/bt-short.txt"
expect 65 "bt-short.txt: a BioTrace export has its samples from line 15: this one has 12 lines" "$E" "$TMP/text/bt-short.txt" -o "$TMP/x.csv"
done_testing
