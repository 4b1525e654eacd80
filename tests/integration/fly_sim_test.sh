#!/usr/bin/env bash
# fly_sim, as scripts/fly-sim runs it, on the example missions: flies both
# formats to a landing and writes every output; refuses the bad mission.
# fly_sim's default is the fusion; the flights that check the mission's
# outcome on truth plus noise ask for --estimator truth.
#   fly_sim_test.sh FLY_SIM MISSIONS_DIR
set -u
bin="$1"; missions="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

for m in hold_survey.json hold_survey.plan; do
  log="$("$bin" "$missions/$m" --estimator truth --out "$out/$m")" || fail "$m: exit $? ($log)"
  grep -q "final phase disarmed, landed, wall hits 0" <<<"$log" || fail "$m: $log"
  for f in flight.csv truth.tum events.csv plot.png; do
    [ -s "$out/$m/$f" ] || fail "$m: no $f"
  done
  head -c 8 "$out/$m/plot.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a" || fail "$m: plot.png is not a PNG"
  rows=$(($(wc -l <"$out/$m/flight.csv") - 1))
  [ "$rows" -gt 500 ] || fail "$m: only $rows flight samples"
done
[ "$(grep -c ',capture,' "$out/hold_survey.json/events.csv")" -eq 5 ] || fail "json: expected 5 captures"
[ "$(grep -c ',capture,' "$out/hold_survey.plan/events.csv")" -eq 3 ] || fail "plan: expected 3 captures"

"$bin" "$missions/hold_survey.json" --estimator truth --wind --seed 3 --out "$out/wind" >/dev/null || fail "windy flight did not end safe"
# A failsafe landing is not a success: exit 3, the unreached waypoints and the
# failsafe's first action and time named.
"$bin" "$missions/hold_survey.json" --estimator truth --fault height-lost@20 --out "$out/fault" >"$out/fault.log"
rc=$?
[ "$rc" -eq 3 ] || fail "height-lost flight: exit $rc, expected 3 (failsafe landing): $(cat "$out/fault.log")"
grep -q "failsafe: land-here (height-lost)" "$out/fault.log" || fail "height-lost: $(cat "$out/fault.log")"
grep -q "^failsafe first acted at 2[0-9]\.[0-9] s: land-here (height-lost)$" "$out/fault.log" ||
  fail "height-lost: no first failsafe action with its time: $(cat "$out/fault.log")"
grep -q "^waypoint 6: not reached$" "$out/fault.log" || fail "height-lost: waypoint 6 not named unreached: $(cat "$out/fault.log")"
grep -q -- "-1\.000 m" "$out/fault.log" && fail "height-lost: an unreached waypoint printed as a distance: $(cat "$out/fault.log")"
grep -q "^unreached waypoints: .*6 (of 7)$" "$out/fault.log" || fail "height-lost: no unreached list: $(cat "$out/fault.log")"
grep -q "^outcome: failsafe landing" "$out/fault.log" || fail "height-lost: no outcome line: $(cat "$out/fault.log")"
# A fault timed after the flight's end is named, not silently dropped.
err="$("$bin" "$missions/hold_survey.json" --estimator truth --fault height-lost@500 --out "$out/late" 2>&1 >/dev/null)"
grep -q "^fly_sim: warning: --fault height-lost@500 never fired: the flight ended at " <<<"$err" ||
  fail "a fault after the end: no warning: $err"
# The estimate's error is scored only while the estimate claimed it valid: a
# lost position is reported as time, not as error.
"$bin" "$missions/hold_survey.json" --estimator truth --fault position-lost@20 --out "$out/lost" >"$out/lost.log"
grep -Eq "position invalid [1-9][0-9]*\.[0-9] s" "$out/lost.log" || fail "position-lost: invalid time not reported: $(cat "$out/lost.log")"

# On the fusion's estimate (the estimation loop on the simulated sensors): it
# ends on the floor whatever the failsafe did, writes the sources it used, and
# a laser unplugged mid-flight shows in the fusion's health.
log="$("$bin" "$missions/hold_survey.json" --out "$out/fusion")" || fail "fusion: exit $? ($log)"
grep -q "final phase disarmed, landed, wall hits 0" <<<"$log" || fail "fusion: $log"
grep -q "^estimator: fusion" <<<"$log" || fail "fusion is not the default: $log"
head -1 "$out/fusion/flight.csv" | grep -q ",position_valid,height_valid,position_sigma,sources$" || fail "fusion: flight.csv header"
grep -q "laser+mirror_height+baro+tracker$" "$out/fusion/flight.csv" || fail "fusion: no sample with every source in use"
log="$("$bin" "$missions/hold_survey.json" --estimator fusion --fault laser-unplugged@8 --out "$out/unplugged")" ||
  fail "laser unplugged: exit $? ($log)"
grep -q "source laser .* at the end timeout" <<<"$log" || fail "laser unplugged: fusion health: $log"
"$bin" "$missions/hold_survey.json" --estimator truth --fault laser-unplugged@8 >/dev/null 2>&1 && fail "a sensor fault without the fusion was accepted"

err="$("$bin" "$missions/bad_outside_hold.json" --out "$out/bad" 2>&1)"
rc=$?
[ "$rc" -eq 2 ] || fail "bad mission: exit $rc, expected 2"
grep -q "refused before take-off: mission rejected: waypoint 1: field 'z'" <<<"$err" || fail "bad mission: $err"
[ ! -e "$out/bad/flight.csv" ] || fail "bad mission wrote a flight"
"$bin" "$missions/hold_survey.json" --fault nonsense@1 >/dev/null 2>&1 && fail "a bad --fault was accepted"
echo "ok"
