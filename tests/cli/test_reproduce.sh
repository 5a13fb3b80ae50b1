#!/usr/bin/env bash
# A reduced reproduction of the paper (scripts/reproduce.mk, which `make figures` and `make
# reproduce` run): 8 simulated participants, K = 1 and 2, two b_a levels. Every figure (PNG
# and PDF) and the report must exist and be non-empty, the report's numbers must hold the
# properties it reports, and a second run must redo nothing.
source "$(dirname "$0")/lib.sh"
command -v gnuplot >/dev/null || fail "gnuplot is missing (scripts/install-deps installs gnuplot-nox)"
"$BIN/vr-simulate" --subjects 8 --seed 5 -o "$TMP/study" --quiet
run() {
  make --no-print-directory -s -j2 -f "$SRC/scripts/reproduce.mk" BIN="$BIN" OUT="$TMP/out" STUDY="$TMP/study" \
    PROBLEM="$SRC/sample_data/problems/intersection.json" K_RANGE="1 2" TEST_SUBJECTS=3 B_A="3 2" "$@"
}
run reproduce 2>"$TMP/make.err" || fail "reproduce failed: $(cat "$TMP/make.err")"
for f in flights eda phasic likelihood prediction hulls paths em-trace extrapolation attention front; do
  for ext in png pdf; do check "$f.$ext is written" test -s "$TMP/out/figures/$f.$ext"; done
done
check "PNG files are PNG" bash -c "file '$TMP/out/figures/paths.png' | grep -q 'PNG image'"
check "the report is written" test -s "$TMP/out/report.md"
"$PY" - "$TMP/out/report.md" <<'PYEOF' || fail "the report's numbers"
import re, sys
text = open(sys.argv[1]).read()
def table(title):
    block = text.split(f"## {title}")[1].split("\n## ")[0]
    lines = [l for l in block.splitlines() if l.startswith("| ") and not l.startswith("| model") and not l.startswith("| stage")]
    return [[c.strip() for c in l.strip("|").split("|")] for l in lines]
models = {r[0]: r for r in table("Models on the test subjects")}
number = lambda s: float(s.replace(",", ""))
assert set(models) == {"gauss", "hmm1", "hmm2", "truth"}, models
for k in ("hmm1", "hmm2"):
    assert number(models[k][4]) > number(models[k][3]) - 1e9  # columns parse
    assert number(models[k][4]) > number(models["gauss"][4]), models  # HMM beats the baseline on test
    assert number(models[k][5]) > 0 and float(models[k][6]) < 0.01, models[k]
accuracy = float(re.search(r"agrees with the simulator's truth on ([0-9.]+)%", text).group(1))
assert accuracy > 60, accuracy
paths = table("Planned flight paths")
assert len(paths) == 6 and all(r[6] in ("converged", "converged_acceptable", "kept_initial_guess") for r in paths), paths
for r in paths:
    assert number(r[3]) >= 2.0 - 1e-6  # the clearance holds (2 m in the problem)
# Under the simulator's truth: the oracle is the optimum of the true cost, so no learned
# model's path may beat it at the same b_a (if one does, the solver is at fault); the
# comparison of the two learned models is reported, whichever way it goes.
truth = table("Paths under the simulator's truth")
assert len(truth) == 6, truth
for r in truth:
    assert number(r[8]) >= -1e-6 * number(r[7]), r  # regret
assert "The oracle's true cost is the least at every b_a." in text
assert re.search(r"hmm2's regret is below least squares' at [0-2] of the 2 thresholds, equal at [0-2], above at [0-2]", text)
models_truth = [r for r in table("Models on the test subjects") if r[0] == "truth"]
assert len(models_truth) == 1 and number(models_truth[0][7]) > 0, models_truth  # its MSE on y
stages = {r[0] for r in table("Run time of each stage")}
assert {"eda-preprocess", "feature-extract", "arousal-eval", "hmm-fit-K2"} <= stages, stages
PYEOF
checks=$((checks + 1))
touch "$TMP/stamp"
run reproduce 2>/dev/null
check "a second run redoes nothing" test -z "$(find "$TMP/out" -type f -newer "$TMP/stamp")"
# A participant of an earlier, larger study left in the same OUT is not reported.
cp "$TMP/out/work/eda/P01.json" "$TMP/out/work/eda/P99.json"
"$PY" -c 'import json, sys; d = json.load(open(sys.argv[1])); d["tau1_s"] = 9.87; json.dump(d, open(sys.argv[1], "w"))' \
  "$TMP/out/work/eda/P99.json"
echo 99 > "$TMP/out/work/times/eda-preprocess-P99"
rm "$TMP/out/report.md"
run reproduce 2>/dev/null
# (Its tau1 would be the top of the report's tau1 range; other figures, the stage times
# among them, may contain the same digits.)
check "a stale participant's tau is not in the report" bash -c \
  "grep -qE 'tau1 [0-9.]+ to [0-9.]+ s' '$TMP/out/report.md' && ! grep -qE 'tau1 [0-9.]+ to 9\.87 s' '$TMP/out/report.md'"
check "nor its run" grep -q '| eda-preprocess | 8 |' "$TMP/out/report.md"
# A study without truth.csv: no attention figure, and the rest as before.
mkdir -p "$TMP/own"
cp "$TMP/study/study.json" "$TMP/own/"
for p in "$TMP"/study/P*; do mkdir -p "$TMP/own/$(basename "$p")"; cp "$p"/{eda,robot,events}.csv "$TMP/own/$(basename "$p")/"; done
make --no-print-directory -s -j2 -f "$SRC/scripts/reproduce.mk" BIN="$BIN" OUT="$TMP/own-out" STUDY="$TMP/own" \
  PROBLEM="$SRC/sample_data/problems/intersection.json" K_RANGE="1" TEST_SUBJECTS=3 B_A="3" figures report 2>/dev/null ||
  fail "reproduce on a study without truth"
check "no attention figure without truth" test ! -e "$TMP/own-out/figures/attention.png"
check "no front figure without a truth model" test ! -e "$TMP/own-out/figures/front.png"
check "the other figures without truth" test -s "$TMP/own-out/figures/paths.png"
check "no attention line without truth" bash -c "! grep -q 'simulator' '$TMP/own-out/report.md'"
done_testing
