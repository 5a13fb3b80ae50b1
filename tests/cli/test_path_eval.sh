#!/usr/bin/env bash
# path-eval end to end: paths planned with the simulator's truth scored under it and
# another model; the penalty against path-plan's own; stdin; every bad input.
source "$(dirname "$0")/lib.sh"
problem="$SRC/sample_data/problems/intersection.json"
truth="$SRC/sample_data/study/truth-model.json"
# Paths that the penalty shapes: b_a = 3, then 2.5 (the truth's peak on the straight route
# is 3.9), gamma = 10, each continued from the one before from b_a = 4 (from the default
# starts b_a = 3 ends in the basin of a wide detour, 16.79 s against 16.16 s).
expect 0 '' "$BIN/path-plan" --problem "$problem" --model "$truth" --threshold 4 -q -o "$TMP/high.json"
expect 0 '' "$BIN/path-plan" --problem "$problem" --model "$truth" --threshold 3 -q \
  --initial "$TMP/high.json" -o "$TMP/oracle.json"
expect 0 '' "$BIN/path-plan" --problem "$problem" --model "$truth" --threshold 2.5 -q \
  --initial "$TMP/oracle.json" -o "$TMP/lower.json"
cp "$truth" "$TMP/truth.json"
"$PY" - "$truth" "$TMP/double.json" <<'PYEOF'
import json, sys
m = json.load(open(sys.argv[1]))
m["gain"] *= 2  # the same response, twice as strong
json.dump(m, open(sys.argv[2], "w"))
PYEOF
expect 0 '^path-eval: scored 2 paths under 2 models' "$BIN/path-eval" "$TMP/oracle.json" "$TMP/lower.json" \
  --model "$TMP/truth.json" --model "$TMP/double.json" --problem "$problem" --threshold 3 -o "$TMP/scores.csv"
check "stdout empty with -o" test ! -s "$TMP/out"
"$PY" - "$TMP/scores.csv" "$TMP/oracle.json" <<'PYEOF' || fail "scores"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert [(r["path"], r["model"]) for r in rows] == [("oracle", "truth"), ("oracle", "double"), ("lower", "truth"), ("lower", "double")], rows
path = json.load(open(sys.argv[2]))
own = rows[0]
# The dense rule is path-plan's own check: the same figure; its quadrature agrees to 1%.
dense = path["verification"]["dense_penalty"]
assert dense > 1e-4, dense
assert abs(float(own["penalty"]) - dense) <= 1e-6 * dense, (own["penalty"], dense)
assert abs(float(own["penalty"]) - path["cost"]["penalty"]) <= 0.01 * dense, (own["penalty"], path["cost"])
assert abs(float(own["cost"]) - path["cost"]["total"]) <= 0.01 * path["cost"]["total"]
assert abs(float(own["duration_s"]) - path["duration_s"]) < 1e-6
assert abs(float(own["min_distance_h1_m"]) - path["verification"]["humans"][0]["min_distance_m"]["exact"]) < 1e-5
assert abs(float(own["arousal_peak_h1"]) - path["verification"]["humans"][0]["max_arousal"]) < 1e-5
# Twice the gain: twice the arousal above the offset, a higher peak, longer above b_a.
double = rows[1]
offset = json.load(open(sys.argv[1].replace("scores.csv", "truth.json")))["offset"]
t_f = float(own["duration_s"])
expected = 2 * float(own["arousal_integral_h1"]) - offset * t_f
assert abs(float(double["arousal_integral_h1"]) - expected) < 1e-6 * expected, (double, expected)
assert float(double["time_above_h1_s"]) > float(own["time_above_h1_s"]) > 0
# The lower threshold's path keeps further away and is above 3 for less time.
lower = rows[2]
assert float(lower["min_distance_h1_m"]) > float(own["min_distance_h1_m"]) + 0.5
assert float(lower["time_above_h1_s"]) < float(own["time_above_h1_s"])
PYEOF

# stdin, the problem's b_a and gamma by default, --above.
expect 0 '' "$BIN/path-eval" - --model "$truth" --problem "$problem" --above 10 < "$TMP/oracle.json"
check "a path from stdin is named stdin" grep -q '^stdin,truth-model,' "$TMP/out"
check "defaults: b_a 1.5, gamma 10; nothing above 10" \
  "$PY" -c 'import csv,sys; r=list(csv.DictReader(open(sys.argv[1])))[0]; assert (r["threshold"], r["gamma"], r["above"], r["time_above_h1_s"]) == ("1.5", "10", "10", "0"), r' "$TMP/out"

# Bad input: usage, missing files, documents of another kind, names that collide.
expect 64 'model' "$BIN/path-eval" "$TMP/oracle.json" --problem "$problem"
expect 64 'problem' "$BIN/path-eval" "$TMP/oracle.json" --model "$truth"
expect 64 "two paths named 'oracle'" "$BIN/path-eval" "$TMP/oracle.json" "$TMP/oracle.json" --model "$truth" --problem "$problem"
expect 64 'threshold' "$BIN/path-eval" "$TMP/oracle.json" --model "$truth" --problem "$problem" --threshold nan
expect 66 "$TMP/none.json: no such file" "$BIN/path-eval" "$TMP/none.json" --model "$truth" --problem "$problem"
expect 65 "$problem: '/format' must be \"saferoute-path\"" "$BIN/path-eval" "$problem" --model "$truth" --problem "$problem"
expect 65 "oracle.json: '/format' must be \"saferoute-arousal-model\"" "$BIN/path-eval" "$TMP/lower.json" --model "$TMP/oracle.json" --problem "$problem"
"$PY" -c 'import json,sys; p=json.load(open(sys.argv[1])); p["dimension"]=3; p["control_points_m"]=[c+[1.6] for c in p["control_points_m"]]; json.dump(p, open(sys.argv[2],"w"))' "$TMP/oracle.json" "$TMP/three.json"
expect 65 "three.json: '/dimension' is 3, the problem's is 2" "$BIN/path-eval" "$TMP/three.json" --model "$truth" --problem "$problem"
printf '{"format": "saferoute-path", "duration_s": 5, "control_points_m": [[0, 0], [1, 1]]}' > "$TMP/short.json"
expect 65 "short.json: '/control_points_m' must list 4 to" "$BIN/path-eval" "$TMP/short.json" --model "$truth" --problem "$problem"
check "failed runs write nothing on stdout" test ! -s "$TMP/out"
# A flight with a 1 h hole (a dropped stream): a warning, and the hole is neither flown nor
# integrated over: the duration and the integrals lose just the one step it replaced.
"$BIN/path-plan" --problem "$problem" --model "$truth" --threshold 2.5 -q --samples 401 \
  --samples-out "$TMP/flight.csv" -o /dev/null
awk -F, 'NR > 202 { $1 = sprintf("%.4f", $1 + 3600) } 1' OFS=, "$TMP/flight.csv" >"$TMP/holed.csv"
expect 0 "holed.csv: 1 step longer than --max-gap 1 s \(the longest 3600.[0-9]+ s\): holes in the record, not integrated over; scored as its 2 flown pieces" \
  "$BIN/path-eval" --flight "$TMP/flight.csv" --flight "$TMP/holed.csv" --model "$truth" --problem "$problem" --threshold 0
"$PY" - "$TMP/out" "$TMP/flight.csv" <<'PYEOF' || fail "the holed flight's scores"
import csv, sys
rows = {r["path"]: r for r in csv.DictReader(open(sys.argv[1]))}
t = [float(r["t_s"]) for r in csv.DictReader(open(sys.argv[2]))]
step = t[201] - t[200]
whole, holed = rows["flight"], rows["holed"]
assert abs(float(holed["duration_s"]) - (float(whole["duration_s"]) - step)) < 1e-5, (holed, step)
# The integral loses one trapezoid of the flight's 400: at most the peak times the step.
lost = float(whole["arousal_integral_h1"]) - float(holed["arousal_integral_h1"])
assert 0 <= lost <= float(whole["arousal_peak_h1"]) * step + 1e-9, lost
PYEOF
checks=$((checks + 1))
done_testing
