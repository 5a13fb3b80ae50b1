#!/usr/bin/env bash
# The paper's protocol on a simulated study of 56 participants: 38/18 subject split, the
# Gaussian baseline and the HMM for K = 1..3 (K = 4 and 5 take as long as the rest together;
# make reproduce sweeps K = 1..5), evaluated on the held-out subjects and checked against
# the simulator's truth. SAFEROUTE_REDUCED=1 (make sanitize): 20 participants, a 14/6
# split, K = 1, 2, and the log-likelihood margin scaled to the 6 test subjects.
source "$(dirname "$0")/lib.sh"
subjects=56 test_count=18 margin=2000 components=(1 2 3)
if [ -n "${SAFEROUTE_REDUCED:-}" ]; then
  subjects=20 test_count=6 margin=600 components=(1 2)
fi
"$BIN/vr-simulate" --subjects "$subjects" --seed 1 -o "$TMP/study" --quiet
bash "$SRC/scripts/extract-study" "$BIN" "$TMP/study" "$TMP/features" truth 2>/dev/null
samples="$TMP/features/samples.csv"
"$BIN/subject-split" "$samples" --test-count "$test_count" --seed 1 --train "$TMP/train.txt" --test "$TMP/test.txt" --quiet
"$BIN/hmm-fit" "$samples" --subjects "$TMP/train.txt" --kind gaussian --quiet -o "$TMP/gauss.json"
models=(--model "$TMP/gauss.json")
for k in "${components[@]}"; do
  "$BIN/hmm-fit" "$samples" --subjects "$TMP/train.txt" -K "$k" --quiet -o "$TMP/hmm$k.json"
  models+=(--model "$TMP/hmm$k.json")
done
# The model as hmm-fit made it before features were held, extrapolation bounded, pi
# floored and EM accelerated: the truth decides between them.
"$BIN/hmm-fit" "$samples" --subjects "$TMP/train.txt" -K 2 --min-spread-position 0 --min-spread-velocity 0 \
  --extrapolation none --initial-floor 0 --acceleration none --quiet -o "$TMP/bare2.json" 2>/dev/null
"$BIN/hmm-fit" "$samples" --subjects "$TMP/train.txt" -K 2 --min-spread-position 0 --min-spread-velocity 0 \
  --quiet -o "$TMP/kept2.json" 2>/dev/null
models+=(--model "$TMP/bare2.json" --model "$TMP/kept2.json")
"$BIN/arousal-eval" "${models[@]}" "$samples" --subjects "$TMP/test.txt" --predictions "$TMP/pred.csv" --quiet -o "$TMP/table.csv"
cat "$TMP/table.csv"
"$PY" "$SRC/scripts/truth_check.py" "$TMP/study" "$TMP/features" "$TMP/pred.csv" hmm2 gauss bare2 kept2 > "$TMP/truth.json"
cat "$TMP/truth.json"
"$PY" - "$TMP/table.csv" "$TMP/truth.json" "$margin" "${components[@]}" <<'PYEOF' || fail "the paper's findings do not hold on the simulated study"
import csv, json, sys
t = {r["model"]: r for r in csv.DictReader(open(sys.argv[1]))}
truth = json.load(open(sys.argv[2]))
gauss = float(t["gauss"]["test_log_likelihood"])
margin = float(sys.argv[3])
for k in map(int, sys.argv[4:]):
    hmm = float(t[f"hmm{k}"]["test_log_likelihood"])
    # "A wide margin": the paper reports lambda > 4000 on real data.
    assert hmm - gauss > margin, (k, hmm, gauss)
    assert float(t[f"hmm{k}"]["p_value"]) < 0.01
assert truth["attention_agreement"] >= 0.85, truth
assert truth["rmse_hmm2"] < truth["rmse_gauss"], truth
# Bounded, pi floored, accelerated, every feature kept: no worse than the bare model where
# the data are (to 0.1%; measured 0.20371 against 0.20372 on the 56 participants). With z and
# vz held (the default) 1.2% worse (0.2062): the tracker noise in z carried a little of
# each flight's identity, which the 165-term model used.
assert truth["rmse_kept2"] <= 1.001 * truth["rmse_bare2"], truth
assert truth["rmse_hmm2"] <= 1.015 * truth["rmse_bare2"], truth
PYEOF
checks=$((checks + 1))
# Off the routes (straight flights at 45 degrees to the roads, 5 to 60 m from the person,
# at 7 m/s), against the simulator's own response there: better than the bare model.
"$PY" - "$TMP/hmm2.json" "$TMP/offroute.csv" <<'PYEOF'
import json, math, sys
z = json.load(open(sys.argv[1]))["features"]["mean"][4]
with open(sys.argv[2], "w") as f:
    f.write("subject,t_s,d_m,ddot_mps,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,y\n")
    for i, (offset, angle) in enumerate((o, a) for o in (5, 15, 30, 60) for a in (45, 135, 225, 315)):
        ux, uy = math.cos(math.radians(angle)), math.sin(math.radians(angle))
        for k in range(600):
            s = -210 + 0.7 * k
            x, y, vx, vy = -offset * uy + s * ux, offset * ux + s * uy, 7 * ux, 7 * uy
            d = math.sqrt(x * x + y * y + z * z)
            f.write(f"L{i:02d},{k / 10:.1f},{d},{(x * vx + y * vy) / d},{x},{y},{z},{vx},{vy},0,0\n")
PYEOF
"$BIN/arousal-eval" --model "$TMP/hmm2.json" --model "$TMP/bare2.json" --model "$TMP/study/truth-model.json" \
  "$TMP/offroute.csv" --predictions "$TMP/offroute-pred.csv" --quiet -o /dev/null
"$PY" - "$TMP/offroute-pred.csv" <<'PYEOF' || fail "off the routes, the bounded model is no better than the bare one"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def rmse(name):
    return math.sqrt(sum((float(r[f"yhat_{name}"]) - float(r["yhat_truth-model"])) ** 2 for r in rows) / len(rows))
print("off the routes, RMSE to the truth: bounded", round(rmse("hmm2"), 3), "bare", round(rmse("bare2"), 3))
assert rmse("hmm2") < rmse("bare2"), (rmse("hmm2"), rmse("bare2"))
PYEOF
checks=$((checks + 1))

# Flight paths from the fitted models (the paper's Section IV), each b_a continuing from
# the previous one: lowering b_a moves the HMM's path away from the person, monotonically.
problem="$SRC/sample_data/problems/intersection.json"
for m in hmm2 gauss; do
  previous=()
  for b in 3 2.5 2 1.5 1; do
    "$BIN/path-plan" --problem "$problem" --model "$TMP/$m.json" --threshold "$b" "${previous[@]}" --quiet -o "$TMP/path-$m-$b.json"
    validate path.schema.json "$TMP/path-$m-$b.json"
    previous=(--initial "$TMP/path-$m-$b.json")
  done
done
"$PY" - "$TMP" <<'PYEOF' || fail "lowering b_a does not move the HMM's path away from the person"
import json, sys
def distance(m, b):
    return json.load(open(f"{sys.argv[1]}/path-{m}-{b}.json"))["verification"]["humans"][0]["min_distance_m"]["exact"]
levels = ["3", "2.5", "2", "1.5", "1"]
for m in ("hmm2", "gauss"):
    print(m, "closest approach (m) for b_a", levels, [round(distance(m, b), 3) for b in levels])
for m in ("hmm2", "gauss"):
    for b in levels:
        p = json.load(open(f"{sys.argv[1]}/path-{m}-{b}.json"))
        dense, reported = p["verification"]["dense_penalty"], p["cost"]["penalty"]
        # The penalty that was minimised is the one the dense rule measures.
        assert abs(reported - dense) <= max(0.01 * dense, 1e-9), (m, b, reported, dense)
d = [distance("hmm2", b) for b in levels]
assert all(b >= a - 1e-3 for a, b in zip(d, d[1:])) and d[-1] > d[0] + 0.2, d
PYEOF
checks=$((checks + 1))
done_testing
