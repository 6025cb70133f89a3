#!/usr/bin/env bash
# Sets up what is needed and runs every check and test of the project (what CI runs).
set -euo pipefail
cd "$(dirname "$0")/.."
# A one-off full build gains nothing from incremental state, which costs gigabytes of disk.
export CARGO_INCREMENTAL=0

./scripts/setup-system.sh
echo "== UI: npm packages from the lock file, unit tests (Vitest), build"
./scripts/ui.sh
(cd ui && npm test)
echo "== test drawings (ezdxf)"
./scripts/dxf-fixtures.sh
export RECONTOUR_DXF_FIXTURES="$PWD/target/dxf-fixtures"

echo "== format"
cargo fmt --all -- --check
echo "== lint"
cargo clippy --workspace --all-targets --locked -- -D warnings
echo "== tests"
if command -v cargo-nextest >/dev/null 2>&1; then
  cargo nextest run --workspace --locked --no-fail-fast
  # nextest does not run doctests
  cargo test --workspace --locked --doc
else
  cargo test --workspace --locked --no-fail-fast
fi
echo "== benchmarks compile (run them with: cargo bench -p recontour-engine)"
cargo bench --workspace --locked --no-run
echo "== end-to-end: the desktop app in its real window (tauri-driver, WebKitWebDriver, Xvfb)"
./scripts/e2e.sh
echo "all checks passed"
