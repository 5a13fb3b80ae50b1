#!/usr/bin/env bash
# path-plan end to end: the sample problem with a small hand-written model, the outputs and
# their schemas, clean stdout (Ipopt prints nothing there), and every bad input.
source "$(dirname "$0")/lib.sh"
# A linear model: arousal rises as the robot comes closer and as it approaches.
"$PY" - "$TMP/model.json" <<'PYEOF'
import json, sys
names = ["d_m", "ddot_mps", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "bearing_cos", "speed_mps",
         "proximity", "approach_near_mps", "speed_near_mps", "bearing_near", "height_near_m"]
exponents = [[0] * 15] + [[int(i == j) for i in range(15)] for j in range(8)]
json.dump({"format": "saferoute-arousal-model", "format_version": 1, "kind": "gaussian",
           "features": {"names": names, "mean": [10, 0, 0, 0, 1.6, 0, 0, 0] + [0] * 7, "sd": [5, 2, 10, 10, 1, 3, 3, 1] + [1] * 7,
                        "held": names[8:]},
           "basis": {"kind": "monomials", "degree": 1, "exponents": exponents},
           "beta": [1.0, -1.0, -0.3, 0, 0, 0, 0, 0, 0], "sigma": 1.0}, open(sys.argv[1], "w"))
PYEOF
problem="$SRC/sample_data/problems/intersection.json"
validate problem.schema.json "$problem"
validate problem.schema.json "$SRC/sample_data/problems/three-trees.json"

expect 0 '^path-plan: converged: t_f' "$BIN/path-plan" --problem "$problem" --model "$TMP/model.json" --threshold 1 -o "$TMP/path.json" --samples 101 --samples-out "$TMP/samples.csv" --hulls 3 --hulls-out "$TMP/hulls.csv"
check "stdout empty with -o" test ! -s "$TMP/out"
validate path.schema.json "$TMP/path.json"
"$PY" - "$TMP/path.json" "$TMP/samples.csv" "$TMP/hulls.csv" <<'PYEOF' || fail "path, samples or hulls"
import csv, json, sys
p = json.load(open(sys.argv[1]))
v = p["verification"]
assert p["control_points_m"][0] == [3, 40] and p["control_points_m"][-1] == [3, -40]
assert abs(p["cost"]["total"] - p["cost"]["time_s"] - p["cost"]["penalty"]) < 1e-9 * p["cost"]["total"]
assert v["max_speed_mps"]["exact"] <= 5 * (1 + 1e-9) and v["max_acceleration_mps2"]["exact"] <= 1.5 * (1 + 1e-9)
assert v["humans"][0]["min_distance_m"]["exact"] >= 2 and all(o["min_distance_m"]["exact"] >= o["radius_m"] for o in v["obstacles"])
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == 101 and list(rows[0])[-2:] == ["d_h1_m", "arousal_h1"]
assert float(rows[-1]["t_s"]) == round(p["duration_s"], 4) and float(rows[0]["y_m"]) == 40
assert max(float(r["speed_mps"]) for r in rows) <= 5 * (1 + 1e-6)
assert min(float(r["d_h1_m"]) for r in rows) >= v["humans"][0]["min_distance_m"]["exact"] - 1e-4
hulls = list(csv.DictReader(open(sys.argv[3])))
assert sorted({int(h["piece"]) for h in hulls}) == list(range(8))
PYEOF
checks=$((checks + 1))
# Ipopt's log goes to stderr only, stdout carries the document alone.
expect 0 'This is Ipopt version 3.11' "$BIN/path-plan" --problem - --model "$TMP/model.json" --threshold 1 --starts 1 --verbose < "$problem"
"$PY" -c 'import json, sys; json.load(open(sys.argv[1]))' "$TMP/out" || fail "stdout is not one JSON document"
# No model needed without humans' penalty; the minimum-time path ignores the model.
expect 0 '' "$BIN/path-plan" --problem "$problem" --gamma 0 -o "$TMP/fast.json" --quiet
expect 0 '' "$BIN/path-plan" --problem "$problem" --gamma 0 --model "$TMP/model.json" -o "$TMP/fast-model.json" --quiet
"$PY" - "$TMP/fast.json" "$TMP/fast-model.json" <<'PYEOF' || fail "gamma = 0 is not the minimum-time path"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert abs(a["duration_s"] - b["duration_s"]) < 1e-6 * a["duration_s"] and b["cost"]["penalty"] == 0
assert a["verification"]["humans"][0]["max_arousal"] is None and b["verification"]["humans"][0]["max_arousal"] is not None
PYEOF
checks=$((checks + 1))
# An ipopt.opt in the working directory is not read (it would stop Ipopt after 1 iteration).
(cd "$TMP" && printf 'max_iter 1\n' > ipopt.opt && "$BIN/path-plan" --problem "$problem" --gamma 0 --starts 1 --quiet -o opt.json) || fail "ipopt.opt was read"
checks=$((checks + 1))
# --hull-tolerance: a tighter guarantee costs time, never a limit. Rest to rest over 20 m:
# every tolerance's last hull gaps within it, t_f falling as it tightens and within about
# the tolerance of the tightest (the gap bounds how much of the limit a hull wastes).
cat > "$TMP/rest.json" <<'EOF'
{"format": "saferoute-path-problem", "format_version": 1, "dimension": 2, "altitude_m": 1.6,
 "start": {"position_m": [0, 0]}, "goal": {"position_m": [20, 0]},
 "limits": {"max_speed_mps": 5, "max_acceleration_mps2": 1.5}, "polynomial": {"degree": 10}}
EOF
for tolerance in 0.5 0.05 0.005 0.0005; do
  expect 0 '' "$BIN/path-plan" --problem "$TMP/rest.json" --hull-tolerance "$tolerance" -o "$TMP/rest-$tolerance.json" --quiet
done
"$PY" - "$TMP" <<'PYEOF' || fail "--hull-tolerance"
import json, sys
tolerances = [0.5, 0.05, 0.005, 0.0005]
paths = [json.load(open(f"{sys.argv[1]}/rest-{t}.json")) for t in tolerances]
times = [p["duration_s"] for p in paths]
for t, p in zip(tolerances, paths):
    r, v = p["refinements"][-1], p["verification"]
    assert r["speed_hull_gap"] <= t and r["acceleration_hull_gap"] <= t, (t, r)
    assert v["max_speed_mps"]["exact"] <= 5 * (1 + 1e-9) and v["max_acceleration_mps2"]["exact"] <= 1.5 * (1 + 1e-9)
    assert p["duration_s"] <= times[-1] * (1 + t + tolerances[-1]), (t, times)
assert all(a > b for a, b in zip(times, times[1:])), times
PYEOF
checks=$((checks + 1))
expect 64 'hull tolerance range 0.0001 to 0.5' "$BIN/path-plan" --problem "$TMP/rest.json" --hull-tolerance 0.9
# Continuing from a previous path (also of a lower degree) reaches the same optimum.
expect 0 '' "$BIN/path-plan" --problem "$problem" --gamma 0 --degree 12 --initial "$TMP/fast.json" --starts 1 -o "$TMP/fast12.json" --quiet
validate path.schema.json "$TMP/fast12.json"

# The reported penalty is the dense rule's (the optimiser's quadrature is refined until it
# is), and an arousal cap holds on the dense samples; exact and limited-memory Hessians
# reach the same optimum.
expect 0 '' "$BIN/path-plan" --problem "$problem" --model "$TMP/model.json" --threshold 0.5 --quiet -o "$TMP/honest.json"
expect 0 '' "$BIN/path-plan" --problem "$problem" --model "$TMP/model.json" --threshold 0.5 --hessian limited-memory --quiet -o "$TMP/lbfgs.json"
expect 0 '' "$BIN/path-plan" --problem "$problem" --model "$TMP/model.json" --gamma 0 --max-arousal 0.6 --quiet -o "$TMP/capped.json" --samples 4001 --samples-out "$TMP/capped.csv"
for f in honest lbfgs capped; do validate path.schema.json "$TMP/$f.json"; done
"$PY" - "$TMP" <<'PYEOF' || fail "penalty, cap or Hessians"
import csv, json, sys
d = sys.argv[1]
h, l, c = (json.load(open(f"{d}/{n}.json")) for n in ("honest", "lbfgs", "capped"))
dense = h["verification"]["dense_penalty"]
assert h["penalty"]["agrees"] and abs(h["cost"]["penalty"] - dense) <= max(0.01 * dense, 1e-9), (h["cost"], dense)
assert h["solver"]["hessian"] == "exact" and l["solver"]["hessian"] == "limited-memory"
assert abs(h["cost"]["total"] - l["cost"]["total"]) <= 1e-6 * h["cost"]["total"], (h["cost"], l["cost"])
assert c["limits"]["max_arousal"] == 0.6 and c["verification"]["humans"][0]["max_arousal"] <= 0.6
assert max(float(r["arousal_h1"]) for r in csv.DictReader(open(f"{d}/capped.csv"))) <= 0.6
PYEOF
checks=$((checks + 1))
expect 65 'the arousal cap -5 is below the predicted arousal of human 1 at the start' "$BIN/path-plan" --problem "$problem" --model "$TMP/model.json" --max-arousal -5 -o "$TMP/nocap.json"
check "no output for an impossible cap" test ! -e "$TMP/nocap.json"
expect 64 '' "$BIN/path-plan" --problem "$problem" --hessian exact-ish

# Infeasible: a wall of obstacles across a narrow region. Exit 1, the reason, no output.
cat > "$TMP/blocked.json" <<'JSON'
{"start": {"position_m": [-10, 0]}, "goal": {"position_m": [10, 0]}, "limits": {"max_speed_mps": 2},
 "region_m": {"min": [-12, -3], "max": [12, 3]},
 "obstacles": [{"shape": "circle", "center_m": [0, 0], "radius_m": 4}]}
JSON
expect 1 'no corridor from the start to the goal: .*closed by obstacle 1' "$BIN/path-plan" --problem "$TMP/blocked.json" -o "$TMP/blocked-path.json"
check "found before any solve" test "$(grep -c "Ipopt" "$TMP/err")" -eq 0
check "no output for a failed plan" test ! -e "$TMP/blocked-path.json"

# Bad input: a clear message and 65 before any solve; usage errors 64; missing files 66.
bad() {  # bad JSON_EDIT MESSAGE: the sample problem edited by the Python expression
  "$PY" -c "import json,sys; p=json.load(open(sys.argv[1])); $1; json.dump(p, open(sys.argv[2],'w'))" "$problem" "$TMP/bad.json"
  expect 65 "$2" "$BIN/path-plan" --problem "$TMP/bad.json" --model "$TMP/model.json" -o "$TMP/bad-path.json"
  check "no output for bad input" test ! -e "$TMP/bad-path.json"
}
bad 'p["start"]["position_m"] = [8, 12.5]' 'the start is inside obstacle 1'
bad 'p["goal"]["position_m"] = [0.5, 0]' 'the goal is inside human 1'
bad 'p["humans"][0]["head_position_m"] = [-4, 3.2, 1.2]' "'/humans/0' has the head inside obstacle 3"
# People whose clearances close the road between two walls of trees: no corridor (exit 1,
# naming them), found before any solve, and nothing written.
bad_scene() {
  "$PY" -c "import json,sys; p=json.load(open(sys.argv[1])); $1; json.dump(p, open(sys.argv[2],'w'))" "$problem" "$TMP/closed.json"
}
bad_scene 'p["region_m"] = {"min": [-10, -45], "max": [10, 45]}; p["humans"] = [{"head_position_m": [x, 0, 1.6], "clearance_m": 2.6} for x in (-8, -4, 0, 4, 8)]'
expect 1 'no corridor from the start to the goal: .*human 1, human 2, human 3, human 4, human 5' \
  "$BIN/path-plan" --problem "$TMP/closed.json" --model "$TMP/model.json" -o "$TMP/closed-path.json"
check "no output without a corridor" test ! -e "$TMP/closed-path.json"
# A deadline: a path or a clear status, never much later than it.
began=$(date +%s%N)
rc=0
"$BIN/path-plan" --problem "$SRC/sample_data/problems/three-trees.json" --model "$TMP/model.json" \
  --time-limit 0.05 -o "$TMP/limited.json" 2>"$TMP/err" || rc=$?
elapsed_ms=$((($(date +%s%N) - began) / 1000000))
check "--time-limit: exit 0 with a path or 1 with the status ($rc)" test "$rc" -eq 0 -o "$rc" -eq 1
if [ "$rc" -eq 0 ]; then validate path.schema.json "$TMP/limited.json"; else
  check "the time limit named" grep -q "time_limit" "$TMP/err"; fi
# The whole process (start-up and output included), with room for a busy machine.
check "--time-limit 0.05 ends within 1 s ($elapsed_ms ms)" test "$elapsed_ms" -lt 1000
bad 'p["limits"]["max_speed_mps"] = 0' "'/limits/max_speed_mps' = 0 is outside the speed limit range 0.001 to 1000 m/s"
bad 'p["limits"]["max_acceleration_mps2"] = -1' "'/limits/max_acceleration_mps2' = -1 is outside the acceleration limit range"
bad 'p["limits"]["max_speed_mps"] = 4' "'/start/velocity_mps' is faster than /limits/max_speed_mps"
bad 'p["polynomial"]["degree"] = 2' "'/polynomial/degree' must be an integer 3 to 60"
bad 'p["obstacles"][0]["radius_m"] = "big"' "'/obstacles/0/radius_m' must be a finite number"
bad 'p["humans"][0]["head"] = [0, 0]' "'/humans/0/head' is not a known member"
bad 'p["humans"][0]["velocity_mps"] = [0, 1, 0.5]' "'/humans/0/velocity_mps' must be 0 in z in a 2-D problem"

# A person walking across the flight: the path document validates, the samples' distance
# to the moving head stays above the clearance, and path-eval scores it with the head moving.
cp "$SRC/sample_data/problems/crossing.json" "$TMP/walking.json"  # a person walks across
validate problem.schema.json "$TMP/walking.json"
expect 0 'converged' "$BIN/path-plan" --problem "$TMP/walking.json" -o "$TMP/walking-path.json" \
  --samples 4001 --samples-out "$TMP/walking.csv"
validate path.schema.json "$TMP/walking-path.json"
check "the moving head's clearance on 4001 samples" "$PY" -c "
import csv, sys
d = min(float(r['d_h1_m']) for r in csv.DictReader(open(sys.argv[1])))
sys.exit(0 if d >= 3 * (1 - 1e-6) else 1)" "$TMP/walking.csv"
expect 0 '' "$BIN/path-eval" "$TMP/walking-path.json" --problem "$TMP/walking.json" \
  --model "$SRC/sample_data/models/approach.json" -o "$TMP/walking-scores.csv"
check "path-eval's exact distance from the moving head" "$PY" -c "
import csv, sys
r = next(csv.DictReader(open(sys.argv[1])))
sys.exit(0 if float(r['min_distance_h1_m']) >= 3 * (1 - 1e-6) else 1)" "$TMP/walking-scores.csv"
# A person on waypoints who turns a corner: the fit's deviation is added to the clearance
# (in the path document), and the samples keep it from the fitted track.
validate problem.schema.json "$SRC/sample_data/problems/corner.json"
expect 0 'converged' "$BIN/path-plan" --problem "$SRC/sample_data/problems/corner.json" \
  -o "$TMP/corner-path.json" --samples 4001 --samples-out "$TMP/corner.csv"
validate path.schema.json "$TMP/corner-path.json"
check "the fitted track's clearance, widened by its deviation, on 4001 samples" "$PY" -c "
import csv, json, sys
c = json.load(open(sys.argv[2]))['verification']['humans'][0]['clearance_m']
d = min(float(r['d_h1_m']) for r in csv.DictReader(open(sys.argv[1])))
sys.exit(0 if 3.2 < c < 4 and d >= c * (1 - 1e-6) else 1)" "$TMP/corner.csv" "$TMP/corner-path.json"
bad 'p["humans"][0]["track_degree"] = 3' "'/humans/0/track_degree' applies to waypoints only"
printf '{"start": {"position_m": [0, NaN]}}' > "$TMP/nan.json"
expect 65 'nan.json:1:.*invalid JSON' "$BIN/path-plan" --problem "$TMP/nan.json"
"$PY" -c "import json,sys; m=json.load(open(sys.argv[1])); m['features']['names'][0]='dist'; json.dump(m, open(sys.argv[2],'w'))" "$TMP/model.json" "$TMP/other.json"
expect 65 "other.json: '/features/names' do not match feature-extract's features" "$BIN/path-plan" --problem "$problem" --model "$TMP/other.json"
expect 64 'needs.*--model|give the arousal model with --model' "$BIN/path-plan" --problem "$problem"
expect 64 '' "$BIN/path-plan" --problem "$problem" --samples 10
expect 64 '' "$BIN/path-plan" --problem "$problem" --degree 2
expect 66 'no-such.json' "$BIN/path-plan" --problem "$TMP/no-such.json"
done_testing
