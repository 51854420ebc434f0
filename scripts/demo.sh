#!/usr/bin/env bash
# Installs what CES needs (Debian 12, as root), builds, and runs the main demo: the mail robot's
# whole pipeline (scripts/mail-demo.sh: examples/mail.ces trained in the simulator in two stages,
# then its test run, gesture session and 2-hour run); prints the reports against the paper's bar
# and writes the figures to out/mail/ (docs/mail-robot.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset default
cmake --build --preset default --parallel 2 --target mail mail_sensors
bash scripts/mail-demo.sh build out/mail
