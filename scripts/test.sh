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
# A passing test removes its scratch folder (tests/support.rs `scratch`): any left in the
# temp dir by this run fails it, by name.
started="$root/target/standalone/started"
touch "$started"
CARGO_TARGET_DIR="$root/target/standalone/target" cargo test --release --workspace "$@"
left=$(find "${TMPDIR:-/tmp}" -maxdepth 1 -name 'swarm-test-*' -newer "$started" | sort)
if [ -n "$left" ]; then
  echo "error: the tests passed but left these scratch folders (remove them at the end of the test):" >&2
  echo "$left" >&2
  exit 1
fi
# the cluster workflow on a real one-node Slurm (docs/REPRODUCE.md), with the binary just built
if [ $# -eq 0 ]; then
  scripts/slurm-test.sh "$root/target/standalone/target/release/swarm"
fi
