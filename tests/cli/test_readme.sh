#!/usr/bin/env bash
# The README's pipeline runs as written.
source "$(dirname "$0")/lib.sh"
sed -n '/<!-- pipeline:begin -->/,/<!-- pipeline:end -->/p' "$SRC/README.md" | sed '/^```/d; /^<!--/d' > "$TMP/pipeline.sh"
check "the README has a pipeline" test -s "$TMP/pipeline.sh"
(cd "$TMP" && PATH="$BIN:$PATH" bash -euo pipefail pipeline.sh) || fail "the README pipeline failed"
checks=$((checks + 1))
check "P01.csv" test -s "$TMP/P01.csv"
check "P02.csv" test -s "$TMP/P02.csv"
check "samples.csv has one header" test "$(grep -c '^subject,' "$TMP/samples.csv")" -eq 1
check "samples.csv has all four participants" test "$(cut -d, -f1 "$TMP/samples.csv" | sort -u | grep -c '^P0')" -eq 4
check "path.json" test -s "$TMP/path.json"
check "scores.csv: two paths under two models" test "$(tail -n +2 "$TMP/scores.csv" | wc -l)" -eq 4
done_testing
