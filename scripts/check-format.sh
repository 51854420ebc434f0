#!/usr/bin/env bash
# The formatting gate: every C++ source under git matches the committed .clang-format
# (clang-format 14, Debian's). The test command runs it first; `--fix` formats the files instead.
# Generated files (tests/translate/*.expect, cesc's output) are not sources and are not checked.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cpp.in')
if [ "${1:-}" = "--fix" ]; then
  clang-format-14 -i "${files[@]}"
  exit 0
fi
if ! clang-format-14 --dry-run -Werror "${files[@]}"; then
  echo "check-format: the files above differ from .clang-format; run scripts/check-format.sh --fix" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files formatted as .clang-format says"
