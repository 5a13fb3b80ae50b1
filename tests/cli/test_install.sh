#!/usr/bin/env bash
# Installed as a user installs it: the tools, man pages, bash completions and schemas under a
# prefix, each tool reporting its name, version and commit; every man page renders without a
# warning and lists the same options as --help; the completion of each tool offers its
# options and their values. In CI (CI=true, or SAFEROUTE_CLEAN_INSTALL=1) by the command a
# user runs, `make install PREFIX=...`, in a clean copy of the tree's files (a portable
# build of its own, about 4 minutes on 2 cores); elsewhere by cmake --install of this build,
# the same rules.
source "$(dirname "$0")/lib.sh"
BUILD=$(dirname "$BIN")
PREFIX="$TMP/prefix"
if [ "${CI:-}" = true ] || [ -n "${SAFEROUTE_CLEAN_INSTALL:-}" ]; then
  mkdir "$TMP/src"
  if git -C "$SRC" rev-parse --git-dir >/dev/null 2>&1; then  # the files a clone has
    git -C "$SRC" ls-files -z | (cd "$SRC" && tar --null -T - -cf -) | tar -xf - -C "$TMP/src"
  else
    tar -C "$SRC" --exclude='./build*' --exclude=./out -cf - . | tar -xf - -C "$TMP/src"
  fi
  make -C "$TMP/src" install PREFIX="$PREFIX" >"$TMP/install.log" 2>&1 ||
    fail "make install from a clean copy failed: $(tail -30 "$TMP/install.log")"
  checks=$((checks + 1))
else
  cmake --install "$BUILD" --prefix "$PREFIX" >/dev/null
fi
tools=(vr-simulate eda-preprocess eda-track feature-extract hmm-fit arousal-eval arousal-track subject-split path-plan path-eval path-follow path-rank)
version=$(sed -nE 's/^project\(saferoute VERSION ([0-9.]+).*/\1/p' "$SRC/CMakeLists.txt")
check "the schemas are installed" test -f "$PREFIX/share/saferoute/schemas/path.schema.json"
# The options of the option lines of a text (an indented line that starts with a dash),
# --long spellings only (short ones are aliases of long ones).
options_of() {
  { grep -E '^ +-' || true; } | grep -oE -- '(^|[ ,])--[a-z][a-z0-9-]*' | tr -d ' ,' | sort -u
}
for t in "${tools[@]}"; do
  expect 0 - "$PREFIX/bin/$t" --version
  check "$t --version: name, version, commit" grep -qE "^$t saferoute $version \([0-9a-z-]+\)$" "$TMP/out"
  page="$PREFIX/share/man/man1/$t.1"
  check "$t has a man page" test -f "$page"
  MANWIDTH=1000 MAN_KEEP_FORMATTING= man --warnings -E UTF-8 -l "$page" 2>"$TMP/man-err" |
    col -b >"$TMP/man.txt"
  check "man $t renders without warnings" test ! -s "$TMP/man-err"
  for section in NAME SYNOPSIS DESCRIPTION OPTIONS "EXIT STATUS" FILES EXAMPLES; do
    check "man $t has $section" grep -q "^$section" "$TMP/man.txt"
  done
  "$PREFIX/bin/$t" --help | options_of >"$TMP/help-options"
  options_of <"$TMP/man.txt" >"$TMP/man-options"
  check "man $t lists the options of --help" diff "$TMP/help-options" "$TMP/man-options"
  completion="$PREFIX/share/bash-completion/completions/$t"
  check "$t has a completion" test -f "$completion"
  # Complete "TOOL --" in a bash session with the installed script loaded.
  bash -c "source '$completion'; COMP_WORDS=($t --); COMP_CWORD=1; _saferoute_${t//-/_};
           printf '%s\n' \"\${COMPREPLY[@]}\"" | sort -u >"$TMP/completed"
  check "$t -- completes every option of --help" bash -c "comm -23 '$TMP/help-options' '$TMP/completed' | (! grep -q .)"
done
# XDF is read by the installed plugin (the tools run on the static C++ runtime, libxdf on
# the shared one): the one under the prefix is the one loaded.
"$PY" "$SRC/tests/tools/write_xdf.py" "$SRC/tests/data/eda/A_eventrelated_100hz.csv" "$TMP/a.xdf" >/dev/null
LD_DEBUG=files "$PREFIX/bin/eda-preprocess" "$TMP/a.xdf" -q -o "$TMP/xdf.csv" 2>"$TMP/loaded"
check "the installed eda-preprocess reads XDF" test -s "$TMP/xdf.csv"
check "through the installed XDF plugin" grep -q "file=$PREFIX/.*/saferoute/saferoute-xdf.so" "$TMP/loaded"
if ldd "$PREFIX/bin/eda-preprocess" | grep -q libasan; then  # make sanitize: shared runtimes
  echo "$(basename "$0"): a sanitized build: the static C++ runtime check is skipped" >&2
else
  check "eda-preprocess is on the static C++ runtime" bash -c "! ldd '$PREFIX/bin/eda-preprocess' | grep -q libstdc++"
fi
bash -c "source '$PREFIX/share/bash-completion/completions/eda-preprocess'
         COMP_WORDS=(eda-preprocess --method c); COMP_CWORD=2; _saferoute_eda_preprocess
         printf '%s\n' \"\${COMPREPLY[@]}\"" >"$TMP/completed"
check "--method c completes to cda and cvx" test "$(sort "$TMP/completed" | tr '\n' ' ')" = "cda cvx "
done_testing
