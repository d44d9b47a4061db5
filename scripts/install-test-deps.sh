#!/usr/bin/env bash
# Installs, where missing, the system packages the tests need (Debian, as root):
# - the campaign's figures draw text with FreeType and a font found through fontconfig;
# - tests/viz.rs opens the HTML replay in headless Chromium;
# - scripts/slurm-test.sh starts a one-node Slurm (slurm-wlm, with munge for its auth).
# Everything else comes from crates.io through cargo.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
missing=()
{ pkg-config --exists freetype2 2>/dev/null && fc-list 2>/dev/null | grep -q .; } ||
  missing+=(pkg-config libfreetype-dev fontconfig fonts-dejavu-core)
command -v chromium >/dev/null 2>&1 || missing+=(chromium)
{ command -v slurmctld && command -v slurmd && command -v sbatch; } >/dev/null 2>&1 || missing+=(slurm-wlm)
command -v munged >/dev/null 2>&1 || missing+=(munge)
# tests/tidy.rs loads every CSV with Python's csv module (stdlib).
command -v python3 >/dev/null 2>&1 || missing+=(python3)
if [ ${#missing[@]} -gt 0 ]; then
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
fi
# tests/viz.rs checks recordings with the official Python MCAP reader and jsonschema (pip).
if ! python3 -c 'import mcap, jsonschema' 2>/dev/null; then
  python3 -m pip --version >/dev/null 2>&1 || { apt-get update -qq; apt-get install -y -qq python3-pip >/dev/null; }
  python3 -m pip install -q mcap==1.6.0 jsonschema==4.26.0 2>/dev/null ||
    python3 -m pip install -q --break-system-packages mcap==1.6.0 jsonschema==4.26.0
fi
