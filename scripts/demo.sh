#!/usr/bin/env bash
# Installs what CES needs (Debian 12, as root), builds, and runs the main demo: the paper's mail
# robot (examples/mail.ces) trained in the simulator, then delivering on its own; prints both
# reports against the paper's bar and writes the figures to out/mail/ (docs/mail-robot.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset default
cmake --build --preset default --parallel 2 --target mail
bash scripts/mail-demo.sh build out/mail
