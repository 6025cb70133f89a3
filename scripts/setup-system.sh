#!/usr/bin/env bash
# Installs the Debian packages Recontour needs to build and test. Idempotent: packages that are
# already installed are left alone, and nothing is downloaded when everything is present.
set -euo pipefail

# Build tools for crates with C parts; Python's venv for the DXF writer the tests use (ezdxf);
# WebKitGTK for the Tauri desktop app; WebKitWebDriver, Xvfb and a D-Bus session for driving the
# app's real window in the end-to-end tests; ImageMagick's `import` to capture that window (WebKitGTK's
# own WebDriver screenshot never returns under Xvfb here); poppler-utils and qpdf to check the PDF
# reports as a reader's tools see them.
PACKAGES=(build-essential pkg-config python3 python3-venv
  libwebkit2gtk-4.1-dev librsvg2-dev file libssl-dev
  webkit2gtk-driver xvfb xauth dbus-x11 imagemagick poppler-utils qpdf)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-system: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup-system: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"

command -v cargo >/dev/null || { echo "setup-system: cargo (Rust 1.95) is required; install it with rustup" >&2; exit 1; }
