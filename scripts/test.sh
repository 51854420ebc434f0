#!/usr/bin/env bash
# Installs what CES needs (Debian 12, as root), checks the formatting (scripts/check-format.sh),
# builds everything and runs the whole test suite;
# then the AddressSanitizer + UBSan build of the suite, and with Clang 14 the runtime (warnings as
# errors) and a bounded fuzz run of cesc's lexer pass
# (docs/reliability.md says what each part covers and how to run it on its own).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
step() { printf '== %s (at %dm%02ds)\n' "$1" $((SECONDS / 60)) $((SECONDS % 60)); }
step "formatting (.clang-format)"
bash scripts/check-format.sh
step "build and test (preset default)"
cmake --preset default
cmake --build --preset default --parallel 2
ctest --preset default
step "AddressSanitizer + UndefinedBehaviorSanitizer (preset asan)"
cmake --preset asan
cmake --build --preset asan --parallel 2
ctest --preset asan
step "Clang 14: the runtime with warnings as errors, a bounded fuzz run of cesc's lexer pass (preset fuzz)"
cmake --preset fuzz
cmake --build --preset fuzz --parallel 2
ctest --preset fuzz
step "all passed"
