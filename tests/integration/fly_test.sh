#!/usr/bin/env bash
# fly, as scripts/fly runs it (hardware in the loop), CI-sized: a short hop
# without the camera completes (exit 0) and writes its whole report; with the
# laser unplugged it ends in a failsafe landing (exit 3); the bad mission is
# refused before arming (exit 2) naming the item and field; bad arguments
# exit 2 naming the option.
#   fly_test.sh FLY MISSIONS_DIR
set -u
bin="$1"; missions="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

cat >"$out/short_hop.json" <<'JSON'
{
  "format": "inspection-mav-mission",
  "version": 1,
  "takeoff_height": 1.5,
  "speed": 0.8,
  "waypoints": [{"x": 4.0, "y": 2.5, "z": 1.5, "hold_s": 1, "capture": true}]
}
JSON
# A fault timed after the flight's end never fires: named on stderr, not dropped.
log="$("$bin" "$out/short_hop.json" --no-camera --seed 3 --fault tracker-lost@500 --out "$out/hop" 2>"$out/hop.err")"
rc=$?
[ "$rc" -eq 0 ] || fail "short hop: exit $rc ($log $(cat "$out/hop.err"))"
for f in flight.csv events.csv captures.csv timing.txt summary.txt plot.png; do
  [ -s "$out/hop/$f" ] || fail "short hop: no $f"
done
grep -q "^outcome       completed (exit 0" "$out/hop/summary.txt" || fail "summary: $(cat "$out/hop/summary.txt")"
grep -q "1 of 1 reached" "$out/hop/summary.txt" || fail "summary waypoints: $(cat "$out/hop/summary.txt")"
head -c 8 "$out/hop/plot.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a" || fail "plot.png is not a PNG"
[ "$(grep -vc '^#\|^t,' "$out/hop/captures.csv")" -eq 1 ] || fail "captures.csv: $(cat "$out/hop/captures.csv")"
grep -q "^control " "$out/hop/timing.txt" || fail "timing.txt has no control step: $(cat "$out/hop/timing.txt")"
grep -q "phase " "$out/hop.err" || fail "no progress line on stderr"
grep -q "^fly: warning: --fault tracker-lost@500 never fired: the flight ended at " "$out/hop.err" ||
  fail "a fault after the end: no warning: $(cat "$out/hop.err")"

# A fault with a duration ('_' spelling accepted): the laser out from 6 s to
# 10 s after the start. Without the camera only the tracker gives x-y then
# (the fusion coasts through its occlusions since issue 11's tables, so the
# hop would finish); the battery drained at 7 s makes the failsafe land there
# (exit 3), and flight.csv shows the laser out, then back in.
"$bin" "$out/short_hop.json" --no-camera --seed 3 --fault laser_unplugged@6+4 --fault battery-low@7 --out "$out/unplugged" >"$out/unplugged.log" 2>&1
rc=$?
[ "$rc" -eq 3 ] || fail "laser unplugged: exit $rc, expected 3 ($(cat "$out/unplugged.log"))"
grep -q "^failsafe      first .* at t=[6-9]\." "$out/unplugged/summary.txt" || fail "laser unplugged: $(cat "$out/unplugged/summary.txt")"
laser_at() { awk -F, -v t="$1" 'NR==1{for(i=1;i<=NF;i++) if($i=="laser") c=i; next} $1==t{print $c}' "$out/unplugged/flight.csv"; }
[ "$(laser_at 5.0)" = in ] || fail "laser at 5 s: $(laser_at 5.0)"
[ "$(laser_at 8.0)" = timeout ] || fail "laser at 8 s: $(laser_at 8.0)"
[ "$(laser_at 14.0)" = in ] || fail "laser at 14 s: $(laser_at 14.0)"

err="$("$bin" "$missions/bad_outside_hold.json" --no-camera --out "$out/bad" 2>&1)"
rc=$?
[ "$rc" -eq 2 ] || fail "bad mission: exit $rc, expected 2 ($err)"
grep -q "refused before arming: .*waypoint 1: field 'z'" <<<"$err" || fail "bad mission message: $err"
[ ! -e "$out/bad/flight.csv" ] || fail "bad mission wrote a flight"

check_usage() {  # expected words in the message, then the arguments
  local want="$1"; shift
  local e; e="$("$bin" "$@" 2>&1)"; local rc=$?
  [ "$rc" -eq 2 ] || fail "'$*': exit $rc, expected 2 ($e)"
  grep -q -- "$want" <<<"$e" || fail "'$*': message does not name $want: $e"
}
check_usage "--bogus" "$out/short_hop.json" --bogus
check_usage "--seed" "$out/short_hop.json" --seed x1
check_usage "--duration" "$out/short_hop.json" --duration
check_usage "--fault" "$out/short_hop.json" --fault nonsense@1
check_usage "--fault" "$out/short_hop.json" --fault laser-unplugged@abc
check_usage "--out" "$out/short_hop.json" --out /proc/no-such-dir
echo "ok"
