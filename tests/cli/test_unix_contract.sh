#!/usr/bin/env bash
# The Unix contract on inputs nobody here wrote: no run writes over an input (however the
# output is named), outputs go through links and devices without replacing them, every
# document reader takes a named pipe and <(...), a run's outputs land all or none, and a
# file libxdf cannot take is refused or trimmed before it gets there.
source "$(dirname "$0")/lib.sh"
STUDY="$SRC/sample_data/study"
PROBLEM="$SRC/sample_data/problems/intersection.json"
MODEL="$SRC/sample_data/models/approach.json"
E="$BIN/eda-preprocess"
fast=(--method highpass)  # the decomposition's method does not matter here
sums() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 md5sum); }

# --batch DIR -o DIR: the raw recording is an input; nothing is written, nothing changes.
mkdir "$TMP/rec"
cp "$STUDY/P01/eda.csv" "$TMP/rec/EDA.csv"
sums "$TMP/rec" >"$TMP/before"
expect 64 "the output .*rec/EDA.csv would overwrite an input \(the recording .*rec/EDA.csv\)" \
  "$E" "${fast[@]}" --batch "$TMP/rec" -o "$TMP/rec"
sums "$TMP/rec" >"$TMP/after"
check "the batch left the recordings' folder as it was" cmp "$TMP/before" "$TMP/after"
# A BIDS sidecar is an input too.
mkdir "$TMP/bids"
"$PY" - "$STUDY/P01/eda.csv" "$TMP/bids/sub-01_physio.tsv" <<'PYEOF'
import json, sys
rows = open(sys.argv[1]).read().split("\n")[1:]
open(sys.argv[2], "w").write("".join(r.split(",")[1] + "\n" for r in rows if r))
json.dump({"SamplingFrequency": 100, "StartTime": 0, "Columns": ["SC"]},
          open(sys.argv[2].replace(".tsv", ".json"), "w"))
PYEOF
sums "$TMP/bids" >"$TMP/before"
expect 64 "would overwrite an input \(its sidecar .*sub-01_physio.json\)" \
  "$E" "${fast[@]}" --batch "$TMP/bids" -o "$TMP/bids"
sums "$TMP/bids" >"$TMP/after"
check "the sidecar is untouched" cmp "$TMP/before" "$TMP/after"
# Two recordings of one name: refused before any work.
mkdir "$TMP/twins"
cp "$STUDY/P01/eda.csv" "$TMP/twins/P01.csv"
tr ',' '\t' <"$STUDY/P01/eda.csv" >"$TMP/twins/P01.tsv"
expect 64 "P01.csv and .*P01.tsv would both be written as" "$E" --batch "$TMP/twins" -o "$TMP/twins-out"
check "nothing written" test ! -e "$TMP/twins-out"
# The same folder into another: it works, and the recordings stay as they were.
sums "$TMP/rec" >"$TMP/before"
expect 0 "" "$E" "${fast[@]}" --batch "$TMP/rec" -o "$TMP/rec-out"
check "a batch into another folder writes the recording's outputs" test -s "$TMP/rec-out/EDA.csv" -a -s "$TMP/rec-out/summary.csv"
sums "$TMP/rec" >"$TMP/after"
check "and leaves its input as it was" cmp "$TMP/before" "$TMP/after"

# One recording: -o onto the input, through a symbolic link, a hard link, or "..".
cp "$STUDY/P01/eda.csv" "$TMP/eda.csv"
ln -s "$TMP/eda.csv" "$TMP/soft.csv"
ln "$TMP/eda.csv" "$TMP/hard.csv"
md5sum "$TMP/eda.csv" >"$TMP/sum"
for out in "$TMP/eda.csv" "$TMP/soft.csv" "$TMP/hard.csv" "$TMP/rec/../eda.csv"; do
  expect 64 "-o .* would overwrite an input \(input $TMP/eda.csv\)" "$E" "${fast[@]}" "$TMP/eda.csv" -o "$out"
done
expect 64 "--measures .* would overwrite an input \(input $TMP/eda.csv\)" "$E" "${fast[@]}" "$TMP/eda.csv" --events "$STUDY/P01/events.csv" \
  --measures "$TMP/rec/../soft.csv" -o "$TMP/x.csv"
expect 64 "-o .*x.csv and --report .*x.csv are the same file" "$E" "${fast[@]}" "$TMP/eda.csv" -o "$TMP/x.csv" --report "$TMP/x.csv"
check "the input is unchanged" md5sum -c --quiet "$TMP/sum"
check "nothing else was written" test ! -e "$TMP/x.csv"
for t in hmm-fit subject-split; do
  cp "$SRC/tests/data/eda/A_eventrelated_100hz.csv" "$TMP/samples-$t.csv"
done
expect 64 "would overwrite an input" "$BIN/subject-split" "$TMP/samples-subject-split.csv" --train "$TMP/samples-subject-split.csv" --test "$TMP/t.txt"
expect 64 "--train .*o.txt and --test .*o.txt are the same file" "$BIN/subject-split" "$TMP/samples-subject-split.csv" --train "$TMP/o.txt" --test "$TMP/o.txt"
expect 64 "would overwrite an input \(--problem" "$BIN/path-plan" --problem "$PROBLEM" --model "$MODEL" -o "$PROBLEM"

# An output folder that is missing fails at once, and nothing of the run is written.
features="$TMP/features.csv"
for p in P01 P02; do
  "$BIN/feature-extract" "$STUDY/$p" --phasic "$STUDY/$p/truth.csv" --phasic-column driver_true --quiet
done | awk '!/^#/ && !(/^subject,/ && seen++)' >"$features"
expect 74 "/missing/test.txt: no such folder" "$BIN/subject-split" "$features" --test-count 1 \
  --train "$TMP/train.txt" --test "$TMP/missing/test.txt"
check "the training list is not written" test ! -e "$TMP/train.txt"
states="$TMP/states.csv"
printf 't_s,x_m,y_m,vx_mps,vy_mps\n0,3,40,0,-5\n' >"$states"
expect 74 "/missing/replans.csv: no such folder" "$BIN/path-follow" --problem "$PROBLEM" --model "$MODEL" "$states" \
  --replans "$TMP/missing/replans.csv" -o "$TMP/commands.csv"
check "before the first plan: no commands written" test ! -e "$TMP/commands.csv"

# -o LINK: the link stays, its target is replaced. -o /dev/stdout and a link to it write the
# descriptor (here a file opened for appending: what it held stays).
"$BIN/path-plan" --problem "$PROBLEM" --model "$MODEL" --quiet -o "$TMP/direct.json"
echo old >"$TMP/target.json"
ln -s target.json "$TMP/link.json"
expect 0 "" "$BIN/path-plan" --problem "$PROBLEM" --model "$MODEL" --quiet -o "$TMP/link.json"
check "the link is still a link" test -L "$TMP/link.json"
untimed() { grep -v '_time_s"' "$1"; }  # a path document's timings vary run to run
check "its target holds the path" cmp <(untimed "$TMP/target.json") <(untimed "$TMP/direct.json")
echo "kept" >"$TMP/appended.json"
"$BIN/path-plan" --problem "$PROBLEM" --model "$MODEL" --quiet -o /dev/stdout >>"$TMP/appended.json"
ln -s /proc/self/fd/1 "$TMP/stdout-link"
"$BIN/path-plan" --problem "$PROBLEM" --model "$MODEL" --quiet -o "$TMP/stdout-link" >>"$TMP/appended.json"
check "the file opened for appending keeps its start" test "$(head -1 "$TMP/appended.json")" = kept
check "and holds both paths after it" test "$(grep -c '"format": "saferoute-path"' "$TMP/appended.json")" = 2
check "the link to stdout is still a link" test -L "$TMP/stdout-link"

# -o /dev/null: written, not replaced (the tools before this check replaced the system's
# /dev/null with a regular file, as root).
expect 0 "" "$E" "${fast[@]}" "$TMP/eda.csv" -o /dev/null --report /dev/null
check "/dev/null is still a character device" test -c /dev/null
# -o FIFO: the output streams to the reader; no file replaces the FIFO.
mkfifo "$TMP/out.fifo"
cat "$TMP/out.fifo" >"$TMP/from-fifo.csv" &
reader=$!
expect 0 "" "$E" "${fast[@]}" "$TMP/eda.csv" -o "$TMP/out.fifo"
wait "$reader"
"$E" "${fast[@]}" "$TMP/eda.csv" --quiet -o "$TMP/from-file.csv"
check "the FIFO's reader got the output" cmp "$TMP/from-fifo.csv" "$TMP/from-file.csv"
check "the FIFO is still a FIFO" test -p "$TMP/out.fifo"

# A full device: exit 74 naming it, and none of the run's other outputs written. A node of
# our own (as root), never the system's /dev/full.
if mknod "$TMP/full" c 1 7 2>/dev/null; then
  expect 74 "$TMP/full: write failed: No space left on device" "$E" "${fast[@]}" "$TMP/eda.csv" \
    -o "$TMP/full" --report "$TMP/full-report.json"
  check "the report is not written either" test ! -e "$TMP/full-report.json"
  check "the node is still a character device" test -c "$TMP/full"
  expect 74 "write failed" "$BIN/path-plan" --problem "$PROBLEM" --model "$MODEL" -o "$TMP/full" \
    --samples 10 --samples-out "$TMP/full-samples.csv"
  check "nor path-plan's samples" test ! -e "$TMP/full-samples.csv"
else
  echo "$(basename "$0"): mknod not permitted (not root): the full-device checks are skipped" >&2
fi

# Every document reader through a named pipe and <(...): the same result as from the file.
# through NAME FILE CMD...: runs CMD with @ replaced by FILE, by a FIFO fed FILE, and by
# <(cat FILE); the three outputs must be identical (but for a path document's timings).
through() {
  local keep=cat
  if [ "$1" = --unnamed ]; then  # the output names its input by its stem: left out
    keep="cut -d, -f2-"
    shift
  fi
  local name=$1 file=$2 how arg
  shift 2
  local before=() after=() seen=0
  for arg in "$@"; do
    if [ "$arg" = @ ]; then
      seen=1
    elif [ $seen = 0 ]; then
      before+=("$arg")
    else
      after+=("$arg")
    fi
  done
  rm -f "$TMP/pipe.fifo"
  mkfifo "$TMP/pipe.fifo"
  for how in file fifo substitution; do
    case $how in
      file) "${before[@]}" "$file" "${after[@]}" ;;
      fifo) cat "$file" >"$TMP/pipe.fifo" & "${before[@]}" "$TMP/pipe.fifo" "${after[@]}" ;;
      substitution) "${before[@]}" <(cat "$file") "${after[@]}" ;;
    esac 2>"$TMP/through-err" | grep -v '_time_s"' | $keep >"$TMP/through-$how" ||
      fail "$name through a $how: $(cat "$TMP/through-err")"
    wait
  done
  check "$name: a FIFO gives what the file gives" cmp "$TMP/through-file" "$TMP/through-fifo"
  check "$name: <(...) gives what the file gives" cmp "$TMP/through-file" "$TMP/through-substitution"
}
through "the problem" "$PROBLEM" "$BIN/path-plan" --problem @ --model "$MODEL" --quiet
through "the model" "$MODEL" "$BIN/path-plan" --problem "$PROBLEM" --model @ --quiet
through --unnamed "a path document" "$TMP/direct.json" "$BIN/path-eval" @ --problem "$PROBLEM" --model "$MODEL" --quiet
"$BIN/path-plan" --problem "$PROBLEM" --model "$MODEL" --quiet --samples 200 --samples-out "$TMP/flight.csv" -o "$TMP/p.json"
through --unnamed "a flight" "$TMP/flight.csv" "$BIN/path-eval" --flight @ --problem "$PROBLEM" --model "$MODEL" --quiet
through "an initial path" "$TMP/direct.json" "$BIN/path-plan" --problem "$PROBLEM" --model "$MODEL" --initial @ --quiet
through "the study" "$STUDY/study.json" "$BIN/feature-extract" "$STUDY/P01" --study @ --phasic "$STUDY/P01/truth.csv" --phasic-column driver_true --quiet
through "samples" "$features" "$BIN/subject-split" @ --test-count 1 --train /dev/stdout --test /dev/null --quiet
printf 'P01\n' >"$TMP/subjects.txt"
through "a subject list" "$TMP/subjects.txt" "$BIN/hmm-fit" "$features" --subjects @ --kind gaussian --degree 1 --quiet
echo '{"eda": {"rate_hz": 8}}' >"$TMP/params.json"
through "--params" "$TMP/params.json" "$BIN/vr-simulate" --params @ --print-params
through "a recording" "$TMP/eda.csv" "$E" "${fast[@]}" @ --quiet
through "an events file" "$STUDY/P01/events.csv" "$E" "${fast[@]}" "$TMP/eda.csv" --events @ --measures /dev/stdout -o /dev/null --quiet
through "a phasic signal" "$STUDY/P01/truth.csv" "$BIN/feature-extract" "$STUDY/P01" --phasic @ --phasic-column driver_true --quiet
"$PY" "$SRC/tests/tools/write_xdf.py" "$SRC/tests/data/eda/A_eventrelated_100hz.csv" "$TMP/a.xdf" >/dev/null
through "an XDF recording" "$TMP/a.xdf" "$E" "${fast[@]}" @ --format xdf --quiet

# Documents: format_version checked, --params checked before an option is merged in.
sed 's/"format_version": 1/"format_version": 2/' "$TMP/direct.json" >"$TMP/v2.json"
expect 65 "v2.json: .*/format_version" "$BIN/path-eval" "$TMP/v2.json" --problem "$PROBLEM" --model "$MODEL"
echo null >"$TMP/null.json"
expect 65 "null.json: simulation parameters must be a JSON object" "$BIN/vr-simulate" --params "$TMP/null.json" --rate 10 -o "$TMP/s1"
echo '[1]' >"$TMP/array.json"
expect 65 "array.json: simulation parameters must be a JSON object" "$BIN/vr-simulate" --params "$TMP/array.json" --robot-rate 10 -o "$TMP/s2"
echo '{"eda": 3}' >"$TMP/scalar.json"
expect 65 "scalar.json: " "$BIN/vr-simulate" --params "$TMP/scalar.json" --rate 10 -o "$TMP/s3"
# --force replaces a study, never a folder of one's own, nor one holding the --params read.
mkdir "$TMP/mine" && echo precious >"$TMP/mine/notes.txt"
expect 64 "holds no study.json" "$BIN/vr-simulate" --subjects 1 --force -o "$TMP/mine"
check "the user's folder is untouched" test "$(cat "$TMP/mine/notes.txt")" = precious
"$BIN/vr-simulate" --subjects 1 --quiet -o "$TMP/sim"
cp "$TMP/params.json" "$TMP/sim/params.json"
expect 64 "params.json is inside the folder that would be replaced" "$BIN/vr-simulate" --subjects 1 \
  --params "$TMP/sim/params.json" --force -o "$TMP/sim"
check "the --params file is still there" test -f "$TMP/sim/params.json"

# XDF: a stream without samples (with a clock offset) is left out, not a crash; every
# truncation and a corpus of damaged files are refused with exit 65.
"$PY" - "$SRC/tests/tools" "$TMP/a.xdf" "$TMP/empty-stream.xdf" "$TMP/damaged" <<'PYEOF'
import os, random, struct, sys
sys.path.insert(0, sys.argv[1])
from xdf_writer import chunk, header
good = open(sys.argv[2], "rb").read()
empty = good + header(7, '<?xml version="1.0"?><info><name>Silent</name><type>EEG</type>'
                         '<channel_count>4</channel_count><nominal_srate>100</nominal_srate>'
                         '<channel_format>float32</channel_format></info>')
empty += chunk(4, struct.pack("<I", 7) + struct.pack("<dd", 5000.0, 0.1))
open(sys.argv[3], "wb").write(empty)
os.mkdir(sys.argv[4])
rng = random.Random(1)
for k in range(40):  # truncations at random points, and random bytes flipped
    cut = good[:rng.randrange(5, len(good) - 1)]
    open(f"{sys.argv[4]}/cut{k}.xdf", "wb").write(cut)
    damaged = bytearray(good[:2000])
    for _ in range(8):
        damaged[rng.randrange(4, len(damaged))] = rng.randrange(256)
    open(f"{sys.argv[4]}/flip{k}.xdf", "wb").write(bytes(damaged))
PYEOF
expect 0 "stream 7 \(Silent\) holds no samples: left out" "$E" "${fast[@]}" "$TMP/empty-stream.xdf" -o "$TMP/xdf.csv"
crashes=0 refused=0
for f in "$TMP"/damaged/*.xdf; do
  rc=0
  "$E" "${fast[@]}" "$f" -o "$TMP/d.csv" 2>"$TMP/d.err" || rc=$?
  case $rc in
    0) ;;  # flipped sample bytes can leave a readable file
    65) refused=$((refused + 1)) ;;
    *) crashes=$((crashes + 1)); echo "$f: exit $rc: $(cat "$TMP/d.err")" >&2 ;;
  esac
done
check "no damaged XDF file crashes eda-preprocess or exits other than 0 or 65" test "$crashes" = 0
check "every truncated one is refused" test "$refused" -ge 40
done_testing
