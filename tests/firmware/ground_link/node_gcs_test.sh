#!/usr/bin/env bash
# The flight image against ArduPilot's node-mavlink as its ground station
# (node_gcs_test.cjs). node-mavlink is installed by scripts/setup (this
# script's --install) into a cache folder keyed by node_gcs/package-lock.json,
# outside the work tree.
#   node_gcs_test.sh INSPECTION_MAV   run the test
#   node_gcs_test.sh --install        install the packages (idempotent)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cache_root="${INSPECTION_MAV_CACHE:-/var/cache/inspection-mav}"
key="$(sha256sum "$here/node_gcs/package-lock.json" | cut -c1-16)"
prefix="$cache_root/npm-node-gcs-$key"
if [ "${1:-}" = --install ]; then
  if [ -f "$prefix/.complete" ]; then exit 0; fi
  rm -rf "$prefix" && mkdir -p "$prefix"
  cp "$here/node_gcs/package.json" "$here/node_gcs/package-lock.json" "$prefix/"
  (cd "$prefix" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  touch "$prefix/.complete"
  echo "setup: node-mavlink installed in $prefix"
  exit 0
fi
[ $# -eq 1 ] || { echo "usage: node_gcs_test.sh INSPECTION_MAV | --install" >&2; exit 2; }
if [ ! -f "$prefix/.complete" ]; then
  # scripts/setup --host does not install it; scripts/setup (and so scripts/test) does, or fails.
  echo "node_gcs_test: SKIPPED: node-mavlink is not installed in $prefix (scripts/setup installs it)" >&2
  exit 4
fi
NODE_PATH="$prefix/node_modules" exec timeout 120 node "$here/node_gcs_test.cjs" "$1"
