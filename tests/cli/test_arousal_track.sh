#!/usr/bin/env bash
# arousal-track end to end: the filtered P(attentive) agrees with arousal-eval's offline
# posterior where they must be equal (each subject's last sample), the predictions are
# arousal-eval's, a row leaves the pipe before the next sample arrives, and bad input.
source "$(dirname "$0")/lib.sh"
"$BIN/vr-simulate" --subjects 3 --seed 5 -o "$TMP/s" --quiet
for p in "$TMP"/s/P0*; do
  "$BIN/feature-extract" "$p" --phasic "$p/truth.csv" --phasic-column driver_true --quiet -o "$TMP/$(basename "$p").csv"
done
cat "$TMP"/P0*.csv > "$TMP/all.csv"
"$BIN/hmm-fit" "$TMP/all.csv" -K 2 --degree 2 --quiet -o "$TMP/hmm.json"
"$BIN/hmm-fit" "$TMP/all.csv" --kind gaussian --degree 2 --quiet -o "$TMP/gauss.json"

expect 0 'arousal-track: tracked [0-9]+ samples' "$BIN/arousal-track" --model "$TMP/hmm.json" "$TMP/all.csv" -o "$TMP/track.csv"
check "stdout empty with -o" test ! -s "$TMP/out"
expect 0 '' "$BIN/arousal-eval" --model "$TMP/hmm.json" "$TMP/all.csv" --predictions "$TMP/pred.csv" -o "$TMP/table.csv"
"$PY" - "$TMP/track.csv" "$TMP/pred.csv" <<'PYEOF' || fail "tracked against offline"
import csv, sys
track = list(csv.DictReader(open(sys.argv[1])))
pred = list(csv.DictReader(open(sys.argv[2])))
assert list(track[0].keys()) == ["subject", "t_s", "y", "predicted_y", "p_attentive", "log_likelihood"]
assert len(track) == len(pred), (len(track), len(pred))
for t, p in zip(track, pred):
    assert (t["subject"], t["t_s"], t["y"]) == (p["subject"], p["t_s"], p["y"])
    assert t["predicted_y"] == p["yhat_hmm"], (t, p)
    assert 0 <= float(t["p_attentive"]) <= 1
last = {}
for i, t in enumerate(track):
    last[t["subject"]] = i
for s, i in last.items():  # at a sequence's end, filtered = smoothed
    assert abs(float(track[i]["p_attentive"]) - float(pred[i]["p_attentive_hmm"])) <= 2e-6, s
PYEOF
checks=$((checks + 1))
# stdin gives the same rows; the baseline's P(attentive) is 1.
expect 0 '' "$BIN/arousal-track" --model "$TMP/hmm.json" --quiet < "$TMP/all.csv"
check "stdin = file" cmp "$TMP/out" "$TMP/track.csv"
expect 0 '' "$BIN/arousal-track" --model "$TMP/gauss.json" "$TMP/all.csv" --quiet
check "baseline: p_attentive 1" test "$(cut -d, -f5 "$TMP/out" | tail -n +2 | sort -u)" = 1
expect 0 '' "$BIN/arousal-track" --model "$TMP/s/truth-model.json" "$TMP/all.csv" --quiet
check "truth model: a prediction, no p_attentive" test "$(cut -d, -f5,6 "$TMP/out" | tail -n +2 | sort -u)" = ","

# Live: with the input still open, each sample's row comes out before the next is written.
grep -v '^#' "$TMP/P01.csv" > "$TMP/P01-rows.csv"
head -4 "$TMP/P01-rows.csv" > "$TMP/head.csv"
coproc TRACK { timeout 60 "$BIN/arousal-track" --model "$TMP/hmm.json" --quiet; }
track_pid=$TRACK_PID  # bash unsets TRACK_PID once the coprocess has ended and been reaped
exec {to_track}>&"${TRACK[1]}"
exec {TRACK[1]}>&-  # only to_track is left open: closing it ends the input
sed -n 1,2p "$TMP/head.csv" >&"$to_track"
IFS= read -r -t 20 -u "${TRACK[0]}" header || fail "no header within 20 s"
IFS= read -r -t 20 -u "${TRACK[0]}" first || fail "no row for the first sample within 20 s"
check "the first row is the first sample's" test "${first%%,*}" = P01
sed -n 3p "$TMP/head.csv" >&"$to_track"
IFS= read -r -t 20 -u "${TRACK[0]}" second || fail "no row for the second sample within 20 s"
exec {to_track}>&-
wait "$track_pid" || fail "arousal-track failed on the live stream"
checks=$((checks + 1))

# Bad input: named by file and line; -o leaves nothing behind.
expect 66 'no such file' "$BIN/arousal-track" --model "$TMP/none.json" "$TMP/all.csv"
{ cat "$TMP/head.csv"; echo "P01,999,x,0,0,0,1.6,0,0,0,0.1"; } > "$TMP/bad.csv"
expect 65 "bad.csv:5:" "$BIN/arousal-track" --model "$TMP/hmm.json" "$TMP/bad.csv" -o "$TMP/bad-out.csv"
check "no output left by a failure" test ! -e "$TMP/bad-out.csv"
{ sed -n 1p "$TMP/head.csv"; sed -n 3p "$TMP/head.csv"; sed -n 2p "$TMP/head.csv"; } > "$TMP/back.csv"
expect 65 "back.csv:3:.*time does not increase within subject 'P01'" "$BIN/arousal-track" --model "$TMP/hmm.json" "$TMP/back.csv"
echo "subject,t_s,speed" > "$TMP/cols.csv"
expect 65 "unknown column 'speed'" "$BIN/arousal-track" --model "$TMP/hmm.json" "$TMP/cols.csv"
expect 64 'model' "$BIN/arousal-track" "$TMP/all.csv"
done_testing
