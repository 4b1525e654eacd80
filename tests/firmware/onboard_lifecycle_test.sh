#!/usr/bin/env bash
# The flight image starts, says what it is, runs its loops, and on SIGTERM or
# SIGINT joins them and exits 0; a mission that fails validation is refused
# before anything starts, naming the item and field; a start the preflight
# refuses is reported with its reasons and given up after --start-timeout.
#   onboard_lifecycle_test.sh BINARY EXPECTED_TARGET MISSIONS_DIR [EMULATOR ARGS...]
set -u
bin="$1"; target="$2"; missions="$3"; shift 3
run=("$@" "$bin")
fail() { echo "FAIL: $*"; exit 1; }

out="$("${run[@]}" --version)" || fail "--version exited $?"
grep -q "^inspection-mav [0-9]" <<<"$out" || fail "--version printed no version: $out"
grep -q "target $target" <<<"$out" || fail "--version does not name target $target: $out"

help="$("${run[@]}" --help)" || fail "--help exited $?"
for c in "loop       estimation" "loop       control" "hal        posix"; do
  grep -q "$c" <<<"$help" || fail "--help does not list component '$c'"
done

"${run[@]}" --bogus >/dev/null 2>&1 && fail "an unknown option was accepted"
"${run[@]}" --run-for abc >/dev/null 2>&1 && fail "a bad number was accepted"

for sig in TERM INT; do
  log="$(mktemp)"
  "${run[@]}" --no-realtime --no-devices --status-period 0 2>"$log" &
  pid=$!
  # Wait until it reports running (qemu starts slowly), then signal it.
  for _ in $(seq 100); do grep -q "running" "$log" && break; sleep 0.1; done
  grep -q "running" "$log" || { kill -9 $pid; fail "did not start: $(cat "$log")"; }
  sleep 0.3
  kill -s "$sig" $pid
  wait $pid; rc=$?
  [ $rc -eq 0 ] || fail "SIG$sig: exit status $rc: $(cat "$log")"
  grep -q "all loops joined" "$log" || fail "SIG$sig: no clean shutdown message: $(cat "$log")"
  grep -Eq "control +cycles [1-9]" "$log" || fail "SIG$sig: the control loop never ran: $(cat "$log")"
  rm -f "$log"
done

# Missions: refused by validation (exit 2, the item and field named), a start
# without one, a malformed start pose.
out="$("${run[@]}" --no-realtime --no-devices --mission "$missions/bad_outside_hold.json" 2>&1)"; rc=$?
[ $rc -eq 2 ] || fail "a mission outside the hold: exit $rc, not 2: $out"
grep -q "waypoint 1: field 'z'" <<<"$out" || fail "the refusal does not name the waypoint and field: $out"
grep -q "running" <<<"$out" && fail "the loops started for a refused mission: $out"
"${run[@]}" --start >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "--start without --mission: exit $rc, not 2"
"${run[@]}" --start-pose 1,2 >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "--start-pose with two numbers: exit $rc, not 2"
# No devices: the preflight refuses (no position, no autopilot) and says why; exit 3.
out="$("${run[@]}" --no-realtime --no-devices --status-period 0 --mission "$missions/hold_survey.json" --start \
        --start-timeout 1 2>&1)"; rc=$?
[ $rc -eq 3 ] || fail "a start refused for its whole timeout: exit $rc, not 3: $out"
grep -q "start refused: preflight: .*autopilot-link-lost" <<<"$out" || fail "no refusal with its reasons: $out"
grep -q "all loops joined" <<<"$out" || fail "no clean shutdown after a refused start: $out"

# Devices that cannot be opened are named with their reason at once; --check
# reports each and exits 1; a start is refused naming the required device.
out="$("${run[@]}" --no-realtime --asctec /nonexistent/tty --urg /dev/null --check --check-timeout 0.5 2>&1)"; rc=$?
[ $rc -eq 1 ] || fail "--check with no device answering: exit $rc, not 1: $out"
grep -q "device asctec (/nonexistent/tty) down: faults open failed" <<<"$out" || fail "no device report: $out"
grep -q "check urg /dev/null: DID NOT ANSWER" <<<"$out" || fail "--check does not name the silent device: $out"
grep -q "check: 0 of 2 devices answered" <<<"$out" || fail "no --check summary: $out"
out="$("${run[@]}" --no-realtime --asctec /nonexistent/tty --urg /dev/null --status-period 0 \
        --mission "$missions/hold_survey.json" --start --start-timeout 1 2>&1)"; rc=$?
[ $rc -eq 3 ] || fail "a start without its devices: exit $rc, not 3: $out"
grep -q "start refused: preflight: required device down: asctec urg" <<<"$out" || fail "no device refusal: $out"
# A run that ends while its required devices never answered is not a clean stop: exit 4, each named.
out="$("${run[@]}" --no-realtime --asctec /nonexistent/tty --urg /dev/null --status-period 0 --run-for 1 2>&1)"; rc=$?
[ $rc -eq 4 ] || fail "a run whose devices never answered: exit $rc, not 4: $out"
grep -q "required devices never answered: asctec (/nonexistent/tty: open failed), urg (/dev/null: " <<<"$out" ||
  fail "the devices that never answered are not named: $out"
grep -q "all loops joined" <<<"$out" || fail "no clean shutdown after a run without devices: $out"
out="$("${run[@]}" --no-realtime --asctec /nonexistent/tty --urg /dev/null --require asctec --status-period 0 \
        --run-for 1 2>&1)"; rc=$?
[ $rc -eq 4 ] || fail "a run with --require asctec and no asctec: exit $rc, not 4: $out"
grep -q "never answered: asctec (/nonexistent/tty: open failed)$" <<<"$out" || fail "--require asctec names more: $out"
"${run[@]}" --require asctec,lidar >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "--require with an unknown device: exit $rc, not 2"

# The image catalog: it needs the camera, and a folder that cannot be made is refused while the
# arguments are parsed, like every output (exit 2, the option and the reason named).
out="$("${run[@]}" --no-realtime --no-devices --catalog /tmp/never-made 2>&1)"; rc=$?
[ $rc -eq 2 ] || fail "--catalog without the camera: exit $rc, not 2: $out"
grep -q -- "^inspection-mav: --catalog: needs the camera" <<<"$out" || fail "no reason for the --catalog refusal: $out"
out="$("${run[@]}" --no-realtime --no-devices --camera-calibration vehicle --catalog /proc/no-catalog-here \
        --status-period 0 2>&1)"; rc=$?
[ $rc -eq 2 ] || fail "a catalog that cannot be made: exit $rc, not 2: $out"
grep -q "^inspection-mav: --catalog: cannot write into that directory: .*/proc" <<<"$out" ||
  fail "the catalog's error is not named: $out"
grep -q "running" <<<"$out" && fail "the loops started without their catalog: $out"
catalog_dir="$(mktemp -d)/catalog"
out="$("${run[@]}" --no-realtime --no-devices --camera-calibration vehicle --catalog "$catalog_dir" \
        --status-period 0 --run-for 0.3 2>&1)"; rc=$?
[ $rc -eq 0 ] || fail "a run with a catalog: exit $rc, not 0: $out"
grep -q "capture requests 0 tagged 0 .* into $catalog_dir; captures: 0 stored" <<<"$out" ||
  fail "no capture status line: $out"
[ -f "$catalog_dir/catalog.db" ] || fail "no catalog made in $catalog_dir"
rm -rf "$(dirname "$catalog_dir")"

# --run-for stops by itself.
"${run[@]}" --no-realtime --no-devices --status-period 0 --run-for 0.2 2>/dev/null || fail "--run-for exited non-zero"
echo "PASS"
