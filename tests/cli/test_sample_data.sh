#!/usr/bin/env bash
# The shipped sample study follows the folder contract, is what `make sample-data` makes
# (so it is never stale), and runs through feature-extract.
source "$(dirname "$0")/lib.sh"
study="$SRC/sample_data/study"
check "sample study exists" test -f "$study/study.json"
validate study.schema.json "$study/study.json"
expect 0 '' "$BIN/vr-simulate" --subjects 3 --seed 2024 -o "$TMP/again" --quiet
check "sample_data/study is reproduced byte for byte (run 'make sample-data')" diff -r "$study" "$TMP/again"
for p in "$study"/P*/; do
  expect 0 '' "$BIN/feature-extract" "$p" --phasic "$p/truth.csv" --phasic-column driver_true -o "$TMP/s.csv"
done
done_testing
