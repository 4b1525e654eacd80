#!/usr/bin/env bash
# The flight image flies: inspection-mav itself, in its own process, flies a
# short hop (up to 1 m, 1 m along x, land) through its real drivers over
# pseudo-terminals against the simulated world in another process
# (mav-sim-world, via scripts/fly-realtime). From the world's truth: it took
# off (above 0.7 m), landed (on the floor, motors off) within 0.3 m of the
# landing point, touched no wall; from the image's log: the waypoint was
# reached, it touched down, and it exited 0.
#   flight_image_flies_mission_test.sh BIN_DIR FLY_REALTIME MISSION LAND_X LAND_Y
set -u
bin_dir="$1"; fly="$2"; mission="$3"; land_x="$4"; land_y="$5"
fail() {
  echo "FAIL: $*"
  [ -f "$out/inspection-mav.log" ] && { echo "--- inspection-mav.log"; cat "$out/inspection-mav.log"; }
  [ -f "$out/world.log" ] && { echo "--- world.log"; cat "$out/world.log"; }
  [ -f "$out/truth.csv" ] && { echo "--- truth.csv (last rows)"; tail -n 5 "$out/truth.csv"; }
  exit 1
}
out="$(mktemp -d "${TMPDIR:-/tmp}/mav-flies-mission-XXXXXX")"
trap 'rm -rf "$out"' EXIT

MAV_BIN="$bin_dir" "$fly" "$mission" --seed 3 --start 2,2,0 --timeout 90 --out "$out" >"$out/fly.out" 2>&1
rc=$?
# The world keeps real time only if the machine lets it: when its own steps
# came more than 25 ms late (a machine overloaded far beyond this test's two
# processes; quiet, the world's worst step is 8-14 ms late) and the flight did
# not finish, the flight says nothing about the image: the image's failsafe
# trips on a stall of 50-100 ms (firmware/README.md, "Real time"). Skipped
# then, with the number (ctest's SKIP_RETURN_CODE 77); a failure with the
# world on time fails.
late_ms="$(sed -nE 's/.*max lateness ([0-9.]+) ms.*/\1/p' "$out/world.log" 2>/dev/null | tail -n 1)"
if [ -n "$late_ms" ] && awk -v l="$late_ms" 'BEGIN { exit !(l > 25) }'; then
  if ! grep -Eq "^inspection-mav: event [0-9.]+ touchdown" "$out/inspection-mav.log" ||
     ! grep -Eq "^inspection-mav: event [0-9.]+ waypoint-reached " "$out/inspection-mav.log"; then
    echo "SKIP: the world fell $late_ms ms behind real time (the machine is overloaded); the flight did not finish"
    grep "^inspection-mav: event" "$out/inspection-mav.log"
    exit 77
  fi
fi
[ "$rc" -eq 0 ] || fail "the image exited with status $rc"
[ -s "$out/truth.csv" ] || fail "no truth from the world"
log="$out/inspection-mav.log"
grep -q "^inspection-mav: flight armed" "$log" || fail "the start was not accepted"
grep -Eq "^inspection-mav: event [0-9.]+ waypoint-reached " "$log" || fail "no waypoint-reached event"
grep -Eq "^inspection-mav: event [0-9.]+ touchdown" "$log" || fail "no touchdown event"
grep -q "all loops joined" "$log" || fail "the image did not join its loops"

# t,x,y,z,yaw,on_ground,motors_on,wall_contacts
summary="$(awk -F, -v lx="$land_x" -v ly="$land_y" '
  NR == 1 { next }
  { if ($4 > zmax) zmax = $4; if ($8 > walls) walls = $8; x = $2; y = $3; g = $6; m = $7; n++ }
  END { d = sqrt((x - lx) ^ 2 + (y - ly) ^ 2); printf "%d %.3f %d %d %d %.3f\n", n, zmax, walls, g, m, d }' "$out/truth.csv")"
read -r rows zmax walls on_ground motors dist <<<"$summary"
echo "truth: rows $rows, max height $zmax m, wall contacts $walls, at the end on_ground $on_ground motors_on $motors, $dist m from the landing point"
awk -v z="$zmax" 'BEGIN { exit !(z > 0.7) }' || fail "it never rose above 0.7 m (max $zmax m)"
[ "$walls" -eq 0 ] || fail "$walls wall contacts"
[ "$on_ground" -eq 1 ] && [ "$motors" -eq 0 ] || fail "not landed at the end (on_ground $on_ground, motors_on $motors)"
awk -v d="$dist" 'BEGIN { exit !(d < 0.3) }' || fail "landed $dist m from the landing point ($land_x, $land_y)"
echo "PASS"
