#!/usr/bin/env bash
# Installs, where missing, the system packages the tests need (Debian, as root):
# - the campaign's figures draw text with FreeType and a font found through fontconfig;
# - tests/viz.rs opens the HTML replay in headless Chromium.
# Everything else comes from crates.io through cargo.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
missing=()
{ pkg-config --exists freetype2 2>/dev/null && fc-list 2>/dev/null | grep -q .; } ||
  missing+=(pkg-config libfreetype-dev fontconfig fonts-dejavu-core)
command -v chromium >/dev/null 2>&1 || missing+=(chromium)
# tests/tidy.rs loads every CSV with Python's csv module (stdlib).
command -v python3 >/dev/null 2>&1 || missing+=(python3)
if [ ${#missing[@]} -gt 0 ]; then
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
fi
