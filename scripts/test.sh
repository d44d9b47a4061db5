#!/usr/bin/env bash
# The test command (what `.ci/run` runs): the system packages the tests need, then every
# test of the workspace, run from a copy of the repository's files (those git tracks, and
# new ones it does not ignore) in a fresh folder, then the Slurm workflow
# (scripts/slurm-test.sh). A test, doc or build step that needs a
# file outside the repository fails here, as it would on a fresh clone.
# Extra arguments go to `cargo test` (e.g. `scripts/test.sh -p swarm-world`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-test-deps.sh
root=$PWD
copy="$root/target/standalone/tree"
rm -rf "$copy"
mkdir -p "$copy"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  git ls-files -z --cached --others --exclude-standard |
    while IFS= read -r -d '' f; do [ -e "$f" ] && printf '%s\0' "$f"; done |
    tar --null -T - -cf - | tar -xf - -C "$copy"
else
  tar --exclude=./target --exclude=./.git -cf - . | tar -xf - -C "$copy"
fi
cd "$copy"
CARGO_TARGET_DIR="$root/target/standalone/target" cargo test --release --workspace "$@"
# the cluster workflow on a real one-node Slurm (docs/REPRODUCE.md), with the binary just built
if [ $# -eq 0 ]; then
  scripts/slurm-test.sh "$root/target/standalone/target/release/swarm"
fi
