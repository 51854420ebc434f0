#!/usr/bin/env bash
# Installs what CES needs (Debian 12, as root), builds, and runs the main demo: the paper's §2
# examples and their results.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset default
cmake --build --preset default --parallel 2
./build/examples/paper_examples
