#!/usr/bin/env bash
# vr-simulate end to end: folder layout, determinism, schema, options and failures.
source "$(dirname "$0")/lib.sh"
sim="$BIN/vr-simulate"

expect 0 'simulated 3 of 3' "$sim" --subjects 3 --seed 5 -o "$TMP/a"
check "stdout is empty" test ! -s "$TMP/out"
for f in study.json P01/eda.csv P01/robot.csv P01/events.csv P01/truth.csv P03/truth.csv; do
  check "writes $f" test -s "$TMP/a/$f"
done
check "no temporary folder is left" test -z "$(ls "$TMP" | grep '\.tmp\.' || true)"
check "headers of eda.csv" grep -qx 't_s,sc_uS' <(head -1 "$TMP/a/P01/eda.csv")
check "headers of robot.csv" grep -qx 't_s,x_m,y_m,z_m' <(head -1 "$TMP/a/P01/robot.csv")
check "headers of events.csv" grep -qx 'flight,start_s,end_s' <(head -1 "$TMP/a/P01/events.csv")
check "headers of truth.csv" grep -qx 't_s,attentive,driver_true,tonic_true,arousal_true' <(head -1 "$TMP/a/P01/truth.csv")
check "six flights" test "$(tail -n +2 "$TMP/a/P02/events.csv" | wc -l)" -eq 6
validate study.schema.json "$TMP/a/study.json"
validate model.schema.json "$TMP/a/truth-model.json"

# The truth model's scale of y is feature-extract's on the true driver; its response,
# evaluated by arousal-eval on those samples, is arousal_true / s to within the features'
# estimation error from the 2 mm tracker noise and the 0.25 s smoothing: measured 0.014
# at most, 5e-4 RMS, against a peak of 5.4 (seed 2024); checked where the 10 Hz samples
# meet the 32 Hz truth, every 0.5 s.
"$BIN/feature-extract" "$TMP/a/P02" --phasic "$TMP/a/P02/truth.csv" --phasic-column driver_true \
  --quiet -o "$TMP/p02.csv"
"$PY" - "$TMP/a/truth-model.json" "$TMP/p02.csv" <<'PYEOF' || fail "y_scale is feature-extract's"
import json, sys
model = json.load(open(sys.argv[1]))
scale = float(open(sys.argv[2]).readline().split("/")[1].split()[0])
own = [p for p in model["participants"] if p["id"] == "P02"][0]
assert abs(own["y_scale_uS_per_s"] - scale) < 1e-8 * scale, (own, scale)
PYEOF
expect 0 '' "$BIN/arousal-eval" --model "$TMP/a/truth-model.json" "$TMP/p02.csv" --predictions "$TMP/pred.csv"
check "the truth's row: no likelihood, no parameters" grep -q '^truth-model,simulator-response,,0,,,[0-9]*,,' "$TMP/out"
"$PY" - "$TMP/a" "$TMP/pred.csv" <<'PYEOF' || fail "truth model against arousal_true"
import bisect, csv, json, sys
folder, predictions = sys.argv[1], sys.argv[2]
scale = [p for p in json.load(open(folder + "/truth-model.json"))["participants"] if p["id"] == "P02"][0]["y_scale_uS_per_s"]
truth = list(csv.DictReader(open(folder + "/P02/truth.csv")))
t = [float(r["t_s"]) for r in truth]
errors, peak = [], 0.0
for row in csv.DictReader(line for line in open(predictions) if not line.startswith("#")):
    s = float(row["t_s"])
    i = bisect.bisect_left(t, s - 1e-9)
    if abs(t[i] - s) > 1e-9:
        continue
    expected = float(truth[i]["arousal_true"]) / scale
    errors.append(float(row["yhat_truth-model"]) - expected)
    peak = max(peak, expected)
rms = (sum(e * e for e in errors) / len(errors)) ** 0.5
assert len(errors) > 500 and peak > 2.0, (len(errors), peak)
assert max(abs(e) for e in errors) < 0.01 * peak and rms < 1e-3 * peak, (max(map(abs, errors)), rms, peak)
PYEOF

# Determinism: the same seed gives byte-identical files; another seed does not.
expect 0 '' "$sim" --subjects 3 --seed 5 -o "$TMP/b" --quiet
check "same seed, same bytes" diff -r "$TMP/a" "$TMP/b"
expect 0 '' "$sim" --subjects 3 --seed 6 -o "$TMP/c" --quiet
check "another seed, other data" bash -c "! cmp -s '$TMP/a/P01/eda.csv' '$TMP/c/P01/eda.csv'"

# An existing folder is kept unless --force.
expect 64 'output folder exists \(use --force' "$sim" --subjects 1 -o "$TMP/a"
check "the existing study is untouched" diff -r "$TMP/a" "$TMP/b"
expect 0 '' "$sim" --subjects 1 --seed 5 -o "$TMP/a" --force --quiet
check "--force replaced it" test ! -e "$TMP/a/P02"

# Parameters: printed, overridden, and checked.
expect 0 '' "$sim" --print-params
"$PY" -c 'import json,sys; p=json.load(open(sys.argv[1])); assert p["eda"]["rate_hz"] == 32 and len(p["routes"]) == 3' "$TMP/out" || fail "--print-params"
echo '{"attention": {"mean_attentive_s": 12}, "eda": {"rate_hz": 16}}' > "$TMP/p.json"
expect 0 '' "$sim" --params "$TMP/p.json" --print-params
"$PY" -c 'import json,sys; p=json.load(open(sys.argv[1])); assert p["attention"]["mean_attentive_s"] == 12 and p["eda"]["rate_hz"] == 16' "$TMP/out" || fail "--params"
echo '{"attention": {"mean_attentiv_s": 12}}' > "$TMP/typo.json"
expect 65 "^vr-simulate: $TMP/typo.json: unknown parameter '/attention/mean_attentiv_s'" "$sim" --params "$TMP/typo.json" -o "$TMP/x"
printf '{\n  "eda": {"rate_hz": }\n}\n' > "$TMP/broken.json"
expect 65 "^vr-simulate: $TMP/broken.json:2:[0-9]+: invalid JSON" "$sim" --params "$TMP/broken.json" -o "$TMP/x"
expect 66 "^vr-simulate: $TMP/none.json: no such file" "$sim" --params "$TMP/none.json" -o "$TMP/x"
echo '{"timeline": {"pause_min_s": 50}}' > "$TMP/bad.json"
expect 65 'pause_max_s must be in \[50, 3600\]' "$sim" --params "$TMP/bad.json" -o "$TMP/x"
check "failed runs leave no folder" test ! -e "$TMP/x"
expect 64 'output' "$sim" --subjects 2
expect 64 'subjects' "$sim" --subjects 0 -o "$TMP/x"
expect 74 'cannot create' "$sim" --subjects 1 -o /proc/saferoute-test

# Rates from 4 Hz to 1000 Hz, and a non-integer one.
for rate in 4 31.25 1000; do
  expect 0 '' "$sim" --subjects 1 --rate "$rate" -o "$TMP/r$rate" --quiet
  "$PY" - "$TMP/r$rate/P01/eda.csv" "$rate" <<'PYEOF' || fail "eda.csv at $rate Hz"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
rate = float(sys.argv[2])
assert abs(float(rows[1]["t_s"]) - 1 / rate) < 1e-6, rows[1]
assert all(float(r["sc_uS"]) > 0 for r in rows)
assert 540 < float(rows[-1]["t_s"]) < 720
PYEOF
done
done_testing
