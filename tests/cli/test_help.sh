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
  expect 64 "^$name: .*\(see --help\)" "$tool" --no-such-option
done
done_testing
