#!/usr/bin/env bash
# Every tool: --help and --version on stdout with exit 0; every option documented; unknown
# options are usage errors (64) prefixed with the tool's name.
source "$(dirname "$0")/lib.sh"
for tool in "$BIN"/*; do
  name=$(basename "$tool")
  expect 0 - "$tool" --help
  [ -s "$TMP/out" ] || fail "$name --help printed nothing"
  help="$TMP/$name.help"
  cp "$TMP/out" "$help"
  check "$name --help explains exit codes" grep -q "Exit status: 0 success, 64 usage error" "$help"
  # Each option has a description: on its line after the name and type, or on the next,
  # indented line when the name is long.
  missing=$(sed -n '/^Options:/,/^$/p' "$help" | tail -n +2 | awk '
    /^  -/ { if (pending) print pending; pending = (NF >= 3) ? "" : $0; next }
    /^      / { pending = ""; next }
    END { if (pending) print pending }')
  [ -z "$missing" ] || fail "$name: options without a description: $missing"
  expect 0 - "$tool" --version
  check "$name --version: the tool, saferoute and its version" grep -qE "^$name saferoute [0-9]+\.[0-9]+\.[0-9]+ \(" "$TMP/out"
  expect 64 "^$name: unknown option --no-such-option \(see --help\)" "$tool" --no-such-option
  # With stdin a terminal and no input file: a usage message and exit 64, never a wait
  # (script gives the tool a terminal; vr-simulate reads no input).
  if [ "$name" != vr-simulate ]; then
    rc=0
    timeout 20 script -qec "$tool" /dev/null </dev/null >"$TMP/tty" 2>&1 || rc=$?
    check "$name with a terminal on stdin exits 64 (not $rc)" test "$rc" -eq 64
  fi
done
# eda-preprocess reads stdin by default: with a terminal there, it says so.
check "eda-preprocess says that stdin is a terminal" grep -q "standard input is a terminal" \
  <(script -qec "$BIN/eda-preprocess" /dev/null </dev/null 2>&1 || true)
# An unknown option is reported before a missing required one (CLI11 checks the latter first).
expect 64 "unknown option --phasc" "$BIN/feature-extract" "$SRC/sample_data/study/P01" --phasc x.csv
expect 64 "unknown option -V" "$BIN/eda-preprocess" -V
# Two outputs to stdout would mix: a usage error before any work.
expect 64 "-o and --samples-out both write to stdout" "$BIN/path-plan" \
  --problem "$SRC/sample_data/problems/three-trees.json" -o - --samples 5 --samples-out -
expect 64 "-o, --report and --measures all write to stdout" "$BIN/eda-preprocess" x.csv \
  --report - --measures - --events e.csv
done_testing
