# Helpers for the end-to-end tests: sourced by tests/cli/test_*.sh, which ctest runs with
# BIN (the built tools) and SRC (the source tree) set.
set -euo pipefail
: "${BIN:?BIN must point at the built tools}" "${SRC:?SRC must point at the source tree}"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
PY=/usr/bin/python3
checks=0

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# expect CODE STDERR CMD...: runs CMD; its exit code must be CODE and its stderr must
# match the extended regex STDERR ("" matches anything, "-" demands an empty stderr).
# stdout is kept in $TMP/out, stderr in $TMP/err.
expect() {
  local code=$1 pattern=$2 rc=0
  shift 2
  "$@" >"$TMP/out" 2>"$TMP/err" || rc=$?
  [ "$rc" -eq "$code" ] || fail "expected exit $code, got $rc from: $* ; stderr: $(cat "$TMP/err")"
  if [ "$pattern" = "-" ]; then
    [ ! -s "$TMP/err" ] || fail "stderr of '$*' is not empty: $(cat "$TMP/err")"
  elif [ -n "$pattern" ]; then
    grep -qE -- "$pattern" "$TMP/err" || fail "stderr of '$*' does not match /$pattern/: $(cat "$TMP/err")"
  fi
  checks=$((checks + 1))
}

# check CONDITION_DESCRIPTION CMD...: CMD must succeed.
check() {
  local what=$1
  shift
  "$@" || fail "$what"
  checks=$((checks + 1))
}

validate() {  # validate SCHEMA FILE: the file must follow the schema
  "$PY" "$SRC/tests/tools/validate_json.py" "$SRC/schemas/$1" "$2" || fail "$2 does not follow $1"
  checks=$((checks + 1))
}

done_testing() { echo "$(basename "$0"): $checks checks passed"; }
