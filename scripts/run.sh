#!/usr/bin/env bash
# Sets up what is needed, builds the desktop app and starts it. On first start the case store is
# created (recontour.sqlite in the platform's app-data folder, or $RECONTOUR_DB) with the vehicle
# library and a demo case: the paper's rear-end crash test, set up and already run.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/setup-system.sh
./scripts/ui.sh
cargo build --locked -p recontour-desktop --bin recontour-desktop
exec ./target/debug/recontour-desktop "$@"
