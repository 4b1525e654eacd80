#!/usr/bin/env bash
# node-mavlink as the ground station flies the real-time simulation
# (scripts/fly-realtime --gcs: mav-sim-world and inspection-mav in their own
# processes): node_gcs_flight_test.cjs. Skipped (exit 4) without node-mavlink
# (tests/support/npm; scripts/setup installs it) or when the world fell behind
# real time and the flight did not finish.
#   node_gcs_flight_test.sh BIN_DIR FLY_REALTIME PROVISION_KEY MISSION
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 4 ] || { echo "usage: node_gcs_flight_test.sh BIN_DIR FLY_REALTIME PROVISION_KEY MISSION" >&2; exit 2; }
prefix="$("$here/../../support/npm/install.sh" --prefix)" || exit 4
out="$(mktemp -d "${TMPDIR:-/tmp}/mav-node-gcs-flight-XXXXXX")"
trap 'rm -rf "$out"' EXIT
status=0
NODE_PATH="$prefix/node_modules" timeout 150 node "$here/node_gcs_flight_test.cjs" "$1" "$2" "$3" "$4" "$out" || status=$?
exit "$status"
