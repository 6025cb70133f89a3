#!/usr/bin/env bash
# End-to-end tests of the desktop app in its real window: builds the UI, the app and the
# `recontour` command, then runs src-tauri/tests/e2e.rs under Xvfb with tauri-driver driving
# WebKitWebDriver. Screenshots land in target/e2e-screens/. Expects scripts/setup-system.sh to
# have run (WebKitGTK, webkit2gtk-driver, Xvfb, D-Bus).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v tauri-driver >/dev/null 2>&1; then
  echo "== installing tauri-driver (cargo install, once)"
  cargo install tauri-driver --locked --version 2.1.0
fi
if [ ! -f ui/dist/index.html ]; then
  ./scripts/ui.sh
fi
if [ -z "${RECONTOUR_DXF_FIXTURES:-}" ]; then
  ./scripts/dxf-fixtures.sh
  export RECONTOUR_DXF_FIXTURES="$PWD/target/dxf-fixtures"
fi
cargo build --locked -p recontour-desktop --bin recontour-desktop
cargo build --locked --bin recontour
export RECONTOUR_E2E_APP="$PWD/target/debug/recontour-desktop"
export RECONTOUR_CLI="$PWD/target/debug/recontour"
rm -rf target/e2e-screens
# WebKitGTK under Xvfb: no accessibility bus, no GPU compositing.
export NO_AT_BRIDGE=1 WEBKIT_DISABLE_COMPOSITING_MODE=1
xvfb-run -a -s "-screen 0 1440x900x24" dbus-run-session -- \
  cargo test --locked -p recontour-desktop --test e2e -- --ignored --nocapture --test-threads 1
