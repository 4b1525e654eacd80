#!/usr/bin/env bash
# The flight image against ArduPilot's node-mavlink as its ground station
# (node_gcs_test.cjs); node-mavlink comes from tests/support/npm (scripts/setup
# installs it; without it the test is reported skipped, exit 4).
#   node_gcs_test.sh INSPECTION_MAV
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 1 ] || { echo "usage: node_gcs_test.sh INSPECTION_MAV" >&2; exit 2; }
prefix="$("$here/../../support/npm/install.sh" --prefix)" || exit 4
NODE_PATH="$prefix/node_modules" exec timeout 120 node "$here/node_gcs_test.cjs" "$1"
