#!/usr/bin/env bash
# Flies a two-capture hop hardware-in-the-loop (`fly`; the second picture
# shows a wall as well as the floor), then opens its
# report.html in Debian's Chromium through playwright-core
# (report_in_browser_test.cjs). Without Chromium or the tests' npm packages
# (scripts/setup installs both) the test is reported skipped (exit 4).
#   report_in_browser_test.sh FLY MISSION [SCREENSHOT.png]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -ge 2 ] || { echo "usage: report_in_browser_test.sh FLY MISSION [SCREENSHOT.png]" >&2; exit 2; }
fly="$1" mission="$2" shot="${3:-}"
chromium="${CHROMIUM:-/usr/bin/chromium}"
[ -x "$chromium" ] || { echo "report_in_browser_test: SKIPPED: no $chromium (scripts/setup installs it)" >&2; exit 4; }
prefix="$("$here/../../support/npm/install.sh" --prefix)" || exit 4
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$fly" "$mission" --seed 2 --out "$out/flight" >"$out/fly.log" 2>&1 || { cat "$out/fly.log"; exit 1; }
[ -f "$out/flight/report.html" ] || { echo "fly wrote no report.html"; exit 1; }
CHROMIUM="$chromium" NODE_PATH="$prefix/node_modules" timeout 120 node "$here/report_in_browser_test.cjs" \
  "$out/flight/report.html" $shot
