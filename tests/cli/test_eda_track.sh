#!/usr/bin/env bash
# eda-track end to end: near the offline decomposition, the same rows from stdin and a file,
# each sample out once lag + step seconds of conductance after it have arrived (input still
# open), arousal-track taking y from it live as feature-extract does offline, and bad input.
source "$(dirname "$0")/lib.sh"
"$BIN/vr-simulate" --subjects 2 --seed 5 -o "$TMP/s" --quiet
eda="$TMP/s/P01/eda.csv"  # 32 Hz; the simulator's time constants are 0.75 and 2 s
taus=(--tau1 0.75 --tau2 2)

expect 0 'eda-track: decomposed [0-9]+ samples' "$BIN/eda-track" "$eda" "${taus[@]}" -o "$TMP/live.csv"
check "stdout empty with -o" test ! -s "$TMP/out"
expect 0 '' "$BIN/eda-track" "${taus[@]}" --quiet < "$eda"
check "stdin = file" cmp "$TMP/out" "$TMP/live.csv"
expect 0 '' "$BIN/eda-preprocess" "$eda" "${taus[@]}" --fixed-tau --quiet -o "$TMP/offline.csv"
# The offline driver at the same time constants: 10 s of lag (the default) correlate 0.986
# in the library's test; a shorter lag is further from it.
expect 0 '' "$BIN/eda-track" "$eda" "${taus[@]}" --lag 1 --quiet -o "$TMP/live1.csv"
"$PY" - "$TMP/live.csv" "$TMP/live1.csv" "$TMP/offline.csv" <<'PYEOF' || fail "against the offline driver"
import csv, sys
rows = [list(csv.DictReader(open(p))) for p in sys.argv[1:]]
assert list(rows[0][0].keys()) == ["t_s", "sc_uS", "tonic_uS", "phasic_uS", "driver"]
assert [r["t_s"] for r in rows[0]] == [r["t_s"] for r in rows[2]]
def corr(a, b):
    n = len(a); ma, mb = sum(a) / n, sum(b) / n
    sab = sum((x - ma) * (y - mb) for x, y in zip(a, b))
    return sab / (sum((x - ma) ** 2 for x in a) * sum((y - mb) ** 2 for y in b)) ** 0.5
d = [[float(r["driver"]) for r in t] for t in rows]
c10, c1 = corr(d[0], d[2]), corr(d[1], d[2])
assert c10 > 0.97 and c1 < c10, (c10, c1)
PYEOF
checks=$((checks + 1))

# Live: the first 100 s written and the input left open: every sample up to 100 - 10 (lag)
# - 1 (step) s comes out; nothing after 100 s can yet.
"$PY" - "$BIN/eda-track" "$eda" <<'PYEOF' || fail "live output"
import signal, subprocess, sys
signal.alarm(60)  # a row that never comes fails the test instead of hanging it
rows = open(sys.argv[2]).read().splitlines()
p = subprocess.Popen([sys.argv[1], "--tau1", "0.75", "--tau2", "2", "--quiet"],
                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
p.stdin.write("\n".join(rows[:1 + 3200]) + "\n")  # the header and 100 s at 32 Hz
p.stdin.flush()
last = None
while last is None or last < 89.0 - 1e-9:
    line = p.stdout.readline()
    assert line, "output ended early"
    if not line.startswith("t_s"):
        last = float(line.split(",")[0])
assert last < 100.0, last
p.stdin.close()
rest = p.stdout.read().splitlines()
assert p.wait() == 0
assert float(rest[-1].split(",")[0]) == float(rows[3200].split(",")[0])  # the last sample written
PYEOF
checks=$((checks + 1))

# The live chain: feature-extract's samples of the decomposed signal, and arousal-track
# given the samples without y and the signal itself (--phasic, with feature-extract's y
# scale): the same y, to the digits written, and the same attention.
for p in P01 P02; do
  "$BIN/eda-track" "$TMP/s/$p/eda.csv" "${taus[@]}" --quiet -o "$TMP/$p-live.csv"
  "$BIN/feature-extract" "$TMP/s/$p" --phasic "$TMP/$p-live.csv" --quiet -o "$TMP/$p.csv"
done
cat "$TMP/P01.csv" "$TMP/P02.csv" > "$TMP/all.csv"
"$BIN/hmm-fit" "$TMP/all.csv" -K 2 --degree 2 --quiet -o "$TMP/hmm.json" 2>/dev/null
scale=$(sed -n 's/^# y = phasic \/ \([0-9.]*\).*/\1/p' "$TMP/P01.csv")
grep -v '^#' "$TMP/P01.csv" | cut -d, -f1-10 > "$TMP/P01-no-y.csv"
expect 0 '' "$BIN/arousal-track" --model "$TMP/hmm.json" "$TMP/P01.csv" --quiet -o "$TMP/offline-track.csv"
expect 0 '' "$BIN/arousal-track" --model "$TMP/hmm.json" "$TMP/P01-no-y.csv" --quiet \
  --phasic "$TMP/P01-live.csv" --y-scale "$scale" -o "$TMP/live-track.csv"
"$PY" - "$TMP/offline-track.csv" "$TMP/live-track.csv" <<'PYEOF' || fail "y from the live signal"
import csv, sys
a, b = (list(csv.DictReader(open(p))) for p in sys.argv[1:])
assert len(a) == len(b) > 1000
for r, s in zip(a, b):
    assert r["t_s"] == s["t_s"]
    # y to its 6 written decimals (the scale is written with 9 significant digits)
    assert abs(float(r["y"]) - float(s["y"])) <= 2e-6, (r, s)
    assert abs(float(r["p_attentive"]) - float(s["p_attentive"])) <= 1e-4, (r, s)
PYEOF
checks=$((checks + 1))

# Bad input.
expect 66 'no such file' "$BIN/eda-track" "$TMP/none.csv"
{ head -40 "$eda"; echo "1.3,2.5"; } > "$TMP/off-grid.csv"
expect 65 'off-grid.csv:41: t_s = 1.3 is off the 32 Hz grid' "$BIN/eda-track" "$TMP/off-grid.csv" -o "$TMP/bad-out.csv"
check "no output left by a failure" test ! -e "$TMP/bad-out.csv"
{ head -40 "$eda"; echo "1.21875,250"; } > "$TMP/range.csv"
expect 65 "range.csv:41:9: 'sc_uS' = 250 is outside the skin conductance range" "$BIN/eda-track" "$TMP/range.csv"
printf 't_s,eda\n0,1\n' > "$TMP/cols.csv"
expect 65 "cols.csv:1: missing column 'sc_uS'" "$BIN/eda-track" "$TMP/cols.csv"
head -2 "$eda" > "$TMP/one.csv"
expect 65 'one sample' "$BIN/eda-track" "$TMP/one.csv"
expect 64 'tau2 must be greater' "$BIN/eda-track" "$eda" --tau1 3 --tau2 2
expect 64 'go together' "$BIN/arousal-track" --model "$TMP/hmm.json" "$TMP/P01.csv" --phasic "$TMP/P01-live.csv"
head -200 "$TMP/P01-live.csv" > "$TMP/short-live.csv"
expect 65 'short-live.csv: the phasic signal .* does not reach the sample' "$BIN/arousal-track" \
  --model "$TMP/hmm.json" "$TMP/P01-no-y.csv" --phasic "$TMP/short-live.csv" --y-scale 1
done_testing
