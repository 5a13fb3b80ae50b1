#!/usr/bin/env bash
# Every C++ source follows .clang-format. Skipped (exit 77) where clang-format is missing.
set -euo pipefail
cd "${SRC:?}"
command -v clang-format >/dev/null || { echo "clang-format not installed: skipped"; exit 77; }
files=$(git ls-files '*.cpp' '*.hpp' 2>/dev/null || find lib tools tests bench -name '*.[ch]pp')
clang-format --dry-run -Werror $files
echo "$(echo "$files" | wc -w) files follow .clang-format"
