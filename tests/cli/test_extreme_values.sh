#!/usr/bin/env bash
# Every tool with one number of one input replaced by 1e308, -1e308, 1e-308 (and 1e400 in
# JSON), for every numeric column and member: exit 0 or 65 (path-plan also 1), within a
# time limit, no output left by a failure, and no NaN or infinity in any output.
source "$(dirname "$0")/lib.sh"
"$PY" "$SRC/tests/tools/extreme_values.py" "$BIN" "$TMP" eda-preprocess feature-extract hmm-fit \
  arousal-eval arousal-track "arousal-track --phasic" eda-track path-plan path-follow path-eval \
  vr-simulate || fail "a tool mishandled an extreme value (above)"
checks=$((checks + 1))
done_testing
