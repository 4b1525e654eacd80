#!/usr/bin/env bash
# fusion_replay on a dataset whose imu0 accelerometer is in the sFly sign
# convention (z negated: -9.8 at rest): refused with a message saying so, and
# no figures (before, the height ran to -10 km while the replay claimed the
# estimate valid). The same dataset as rendered replays with no input fault.
# Usage: fusion_replay_wrong_sign_test.sh BIN_DIR
set -euo pipefail
bin="$1"
dir="$(mktemp -d /tmp/mav-wrong-sign-XXXXXX)"
trap 'rm -rf "$dir"' EXIT
"$bin/render_sequence" --name DS2 --frames 40 --texture synthetic --out "$dir/good" >/dev/null 2>&1
cp -r "$dir/good" "$dir/wrong"
awk -F, 'BEGIN { OFS = "," } /^#/ { print; next } { $7 = -$7; print }' "$dir/good/mav0/imu0/data.csv" \
  >"$dir/wrong/mav0/imu0/data.csv"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin/fusion_replay" "$dir/good" --no-tracker --quiet >"$dir/good.out" 2>"$dir/good.err" || fail "the good dataset's replay failed"
if grep -q "input refused" "$dir/good.out" "$dir/good.err"; then fail "the good dataset raised an input fault"; fi

set +e
"$bin/fusion_replay" "$dir/wrong" --no-tracker --quiet >"$dir/wrong.out" 2>"$dir/wrong.err"
rc=$?
set -e
# The dataset reader refuses it before the loop runs (hal/replay/euroc.cpp),
# with the convention it looks like; on the vehicle, where there is no
# reader, the fusion's own check refuses the IMU (fusion_core_heights_test).
[ "$rc" -eq 1 ] || { cat "$dir/wrong.out" "$dir/wrong.err"; fail "exit status $rc, not 1"; }
grep -q "imu0/data.csv" "$dir/wrong.err" || { cat "$dir/wrong.err"; fail "the message does not name imu0"; }
grep -q "gravity's sign" "$dir/wrong.err" || { cat "$dir/wrong.err"; fail "the message does not say gravity's sign"; }
grep -q "camera odometer\|sources " "$dir/wrong.out" && fail "the wrong-sign dataset was replayed"
echo "ok: the wrong sign is refused with its reason"
