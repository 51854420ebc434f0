#!/usr/bin/env bash
# Installs what CES needs (Debian 12, as root), builds everything and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset default
cmake --build --preset default --parallel 2
ctest --preset default
