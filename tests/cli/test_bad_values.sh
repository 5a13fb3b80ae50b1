#!/usr/bin/env bash
# Finite but absurd values and non-numbers, at every boundary: each is bad data (65) or a
# usage error (64) with the place and the range, leaves no output, and ends at once.
source "$(dirname "$0")/lib.sh"
"$BIN/vr-simulate" --subjects 1 --seed 5 --quiet -o "$TMP/s"
P="$TMP/s/P01"
"$BIN/feature-extract" "$P" --phasic "$P/truth.csv" --phasic-column driver_true --rate 2 --quiet -o "$TMP/samples.csv"
"$BIN/hmm-fit" "$TMP/samples.csv" --degree 1 -K 1 --quiet -o "$TMP/model.json"

# replace FILE LINE COLUMN VALUE OUT: a copy of CSV FILE with one field (1-based) replaced.
replace() {
  awk -F, -v OFS=, -v line="$2" -v col="$3" -v value="$4" 'NR == line { $col = value } { print }' "$1" > "$5"
}
# fast CODE STDERR CMD...: expect, and the command must end within 10 s.
fast() {
  local code=$1 pattern=$2
  shift 2
  expect "$code" "$pattern" timeout 10 "$@"
}
gone() { check "no output is left: $1" test ! -e "$1"; }

# Skin conductance: out of range with the place; an electrode off is a warning.
replace "$P/eda.csv" 100 2 1e308 "$TMP/huge-sc.csv"
fast 65 "huge-sc.csv:100:[0-9]+: 'sc_uS' = 1e\+308 is outside the skin conductance range 0 to 100 uS" \
  "$BIN/eda-preprocess" "$TMP/huge-sc.csv" -o "$TMP/out.csv"
gone "$TMP/out.csv"
awk -F, -v OFS=, 'NR >= 1000 && NR < 1096 { $2 = 0 } { print }' "$P/eda.csv" > "$TMP/off.csv"
fast 0 "off.csv:1000:[0-9]+: 96 samples below 0.05 uS \(an electrode off\?\)" \
  "$BIN/eda-preprocess" "$TMP/off.csv" --method highpass -o "$TMP/off-out.csv"
# An event window shorter than a sample period still has a sample: finite measures.
fast 0 "" "$BIN/eda-preprocess" "$P/eda.csv" --method highpass --events "$P/events.csv" \
  --measures "$TMP/short.csv" --window 1.01,1.02 -o "$TMP/short-out.csv"
check "finite measures for a short window" test -z "$(grep -iE 'nan|inf' "$TMP/short.csv")"
# Rates: ranges, not hangs; non-numbers said as such.
fast 64 "--rate: 1e-300 is outside the skin-conductance sampling rate range 1 to 100000 Hz" \
  "$BIN/eda-preprocess" "$P/eda.csv" --rate 1e-300 -o "$TMP/out.csv"
fast 64 "--rate: not a number: 'fast'" "$BIN/eda-preprocess" "$P/eda.csv" --rate fast -o "$TMP/out.csv"
fast 64 "--rate: not a finite number: 'nan'" "$BIN/eda-preprocess" "$P/eda.csv" --rate nan -o "$TMP/out.csv"
fast 64 "--rate: 1e999 is outside" "$BIN/eda-preprocess" "$P/eda.csv" --rate 1e999 -o "$TMP/out.csv"
gone "$TMP/out.csv"
# Time stamps in ms imply a rate below the range.
"$PY" -c "
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
w = csv.writer(open(sys.argv[2], 'w'))
w.writerow(rows[0])
w.writerows([[repr(float(t) * 1000), v] for t, v in rows[1:]])" "$P/eda.csv" "$TMP/ms.csv"
fast 65 "ms.csv:3:[0-9]+: t_s implies a sampling rate of 0.032 Hz, outside the 1 Hz to 100 kHz .*--time-unit ms" \
  "$BIN/eda-preprocess" "$TMP/ms.csv" -o "$TMP/out.csv"

# feature-extract: a robot coordinate, a phasic value, the head position.
replace "$P/robot.csv" 50 2 1e308 "$TMP/robot.csv"
fast 65 "robot.csv:50:[0-9]+: 'x_m' = 1e\+308 is outside the position range -100000 to 100000 m" \
  "$BIN/feature-extract" "$P" --robot "$TMP/robot.csv" --phasic "$P/truth.csv" --phasic-column driver_true -o "$TMP/out.csv"
replace "$P/truth.csv" 5000 3 1e308 "$TMP/truth.csv"
fast 65 "truth.csv:5000:[0-9]+: 'driver_true' = 1e\+308 is outside the phasic signal range" \
  "$BIN/feature-extract" "$P" --phasic "$TMP/truth.csv" --phasic-column driver_true -o "$TMP/out.csv"
fast 64 "--head-position: not a finite number: 'nan'" \
  "$BIN/feature-extract" "$P" --head-position nan,0,1.2 --phasic "$P/truth.csv" --phasic-column driver_true -o "$TMP/out.csv"
fast 64 "--head-position: not a finite number: 'inf'" \
  "$BIN/feature-extract" "$P" --head-position 0,inf,1.2 --phasic "$P/truth.csv" --phasic-column driver_true -o "$TMP/out.csv"
gone "$TMP/out.csv"

# Samples: a feature of 1e308 is rejected by the fit and by the evaluation.
replace "$TMP/samples.csv" 20 3 1e308 "$TMP/huge-x.csv"
fast 65 "huge-x.csv:20:[0-9]+: 'd_m' = 1e\+308 is outside the distance range 0 to 400000 m" \
  "$BIN/hmm-fit" "$TMP/huge-x.csv" -o "$TMP/out.json"
fast 65 "huge-x.csv:20:[0-9]+: 'd_m' = 1e\+308 is outside the distance range" \
  "$BIN/arousal-eval" --model "$TMP/model.json" "$TMP/huge-x.csv" -o "$TMP/out.csv"
gone "$TMP/out.json"
gone "$TMP/out.csv"
fast 64 "--seed: -1 is outside 0 to 9223372036854775807" "$BIN/hmm-fit" "$TMP/samples.csv" --seed -1 -o "$TMP/out.json"
fast 64 "--seed: -1 is outside" "$BIN/vr-simulate" --seed -1 -o "$TMP/sim-out"
fast 64 "--seed: not an integer: '1.5'" "$BIN/subject-split" "$TMP/samples.csv" --seed 1.5
gone "$TMP/out.json"
# R^2 of a constant target is undefined: an empty cell, not 0.
awk -F, -v OFS=, '!/^#/ && NR > 2 { $NF = 0.5 } { print }' "$TMP/samples.csv" > "$TMP/constant-y.csv"
fast 0 "" "$BIN/arousal-eval" --model "$TMP/model.json" "$TMP/constant-y.csv" -o "$TMP/table.csv"
"$PY" -c "
import csv, sys
row = next(csv.DictReader(open(sys.argv[1])))
assert row['r2'] == '' and float(row['mse']) > 0, row" "$TMP/table.csv" || fail "R^2 of a constant target"
checks=$((checks + 1))

# JSON: a number that overflows a double is bad data with its line and column, in every
# document; so is a member of the wrong type.
sed 's/"eda_rate_hz": 32.0/"eda_rate_hz": 1e400/' "$TMP/s/study.json" > "$TMP/study.json"
line=$(grep -n 1e400 "$TMP/study.json" | cut -d: -f1)
fast 65 "study.json:$line:[0-9]+: number out of range: '1e400'" \
  "$BIN/feature-extract" "$P" --study "$TMP/study.json" --phasic "$P/truth.csv" --phasic-column driver_true -o "$TMP/out.csv"
sed 's/"sigma": [0-9.e-]*/"sigma": 1e400/' "$TMP/model.json" > "$TMP/model-1e400.json"
fast 65 "model-1e400.json:[0-9]+:[0-9]+: number out of range: '1e400'" \
  "$BIN/arousal-eval" --model "$TMP/model-1e400.json" "$TMP/samples.csv" -o "$TMP/out.csv"
"$PY" -c "
import json, sys
m = json.load(open(sys.argv[1]))
m['fit']['iterations'] = 'many'
json.dump(m, open(sys.argv[2], 'w'))" "$TMP/model.json" "$TMP/model-type.json"
fast 65 "model-type.json: unexpected JSON content: .*type must be number" \
  "$BIN/arousal-eval" --model "$TMP/model-type.json" "$TMP/samples.csv" -o "$TMP/out.csv"
problem="$SRC/sample_data/problems/intersection.json"
sed 's/"gamma": 10/"gamma": 1e400/' "$problem" > "$TMP/problem-1e400.json"
fast 65 "problem-1e400.json:16:[0-9]+: number out of range: '1e400'" \
  "$BIN/path-plan" --problem "$TMP/problem-1e400.json" --model "$TMP/model.json" -o "$TMP/out.json"
gone "$TMP/out.csv"
# A start at 1e308 is out of range at once (it was a subdivision without end).
sed 's/"position_m": \[3, 40\]/"position_m": [1e308, 40]/' "$problem" > "$TMP/far.json"
fast 65 "'/start/position_m/0' = 1e\+308 is outside the position range" \
  "$BIN/path-plan" --problem "$TMP/far.json" --model "$TMP/model.json" -o "$TMP/out.json"
gone "$TMP/out.json"
# The worst legal scale: 100 km apart, a 50 km obstacle, the largest limits, ends quickly.
cat > "$TMP/huge.json" <<'EOF'
{"dimension": 2, "start": {"position_m": [-99999, 99999]}, "goal": {"position_m": [99999, -99999]},
 "limits": {"max_speed_mps": 1000, "max_acceleration_mps2": 10000},
 "obstacles": [{"shape": "circle", "center_m": [0, 0], "radius_m": 50000}]}
EOF
fast 0 "converged" "$BIN/path-plan" --problem "$TMP/huge.json" -o "$TMP/huge-path.json"
# The worst legal inputs end in bounded time and memory (4 GB of address space; not under
# AddressSanitizer, which reserves more).
bounded() {
  local code=$1 pattern=$2
  shift 2
  if [ -n "${SAFEROUTE_REDUCED:-}" ]; then
    expect "$code" "$pattern" timeout 120 "$@"
  else
    expect "$code" "$pattern" bash -c 'ulimit -v 4194304 && exec timeout 60 "$@"' bounded "$@"
  fi
}
"$PY" -c "
import math
print('t_s,sc_uS')
for i in range(7200):  # two hours at 1 Hz, the lowest rate
    print(f'{i},{5 + math.sin(i / 50):.4f}')" > "$TMP/slow.csv"
bounded 0 "" "$BIN/eda-preprocess" "$TMP/slow.csv" -o "$TMP/slow-out.csv"
bounded 0 "" "$BIN/feature-extract" "$P" --phasic "$P/truth.csv" --phasic-column driver_true --rate 1000 -o "$TMP/fast.csv"
echo '{"timeline": {"baseline_s": 3600, "pause_min_s": 3600, "pause_max_s": 3600, "tail_s": 3600}}' > "$TMP/long.json"
bounded 0 "" "$BIN/vr-simulate" --params "$TMP/long.json" --subjects 1 --rate 1 --robot-rate 1 -o "$TMP/long"
bounded 0 "converged" "$BIN/path-plan" --problem "$TMP/huge.json" --degree 30 -o "$TMP/huge-path.json"
# The simulator: parameters that would make a session without end are out of range.
echo '{"timeline": {"pause_min_s": 1e308, "pause_max_s": 1e308}}' > "$TMP/params.json"
fast 65 "timeline.pause_min_s must be in \[0, 3600\]" "$BIN/vr-simulate" --params "$TMP/params.json" -o "$TMP/sim-out"
gone "$TMP/sim-out"
done_testing
