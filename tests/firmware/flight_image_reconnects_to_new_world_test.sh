#!/usr/bin/env bash
# The flight image's drivers across the process boundary: inspection-mav on
# the pseudo-terminals of one mav-sim-world; that world stops (its ptys hang
# up, the links vanish) and the AscTec and URG drivers report down with the
# disconnect counted; a new world comes up behind the same links and both
# drivers connect again and stream.
#   flight_image_reconnects_to_new_world_test.sh INSPECTION_MAV MAV_SIM_WORLD
set -u
image="$1"; world="$2"
dir="$(mktemp -d "${TMPDIR:-/tmp}/mav-reconnect-XXXXXX")"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  wait 2>/dev/null
  rm -rf "$dir"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; echo "--- image"; cat "$dir/image.log"; exit 1; }
start_world() {
  "$world" --link-dir "$dir/l" >"$dir/$1.out" 2>"$dir/$1.err" &
  pids+=($!)
  for _ in $(seq 100); do grep -q "ready" "$dir/$1.out" && return 0; sleep 0.05; done
  fail "world $1 not ready: $(cat "$dir/$1.err")"
}
# The newest status line of a driver: "inspection-mav: driver NAME STATE up|down connects N ..."
last_status() { grep "^inspection-mav: driver $1 " "$dir/image.log" | tail -n 1; }
wait_for() {  # PATTERN DRIVER SECONDS
  for _ in $(seq $(($3 * 10))); do last_status "$2" | grep -Eq "$1" && return 0; sleep 0.1; done
  return 1
}

start_world w1
w1=${pids[-1]}
"$image" --no-realtime --asctec "$dir/l/asctec" --urg "$dir/l/urg" --run-for 20 --status-period 0.5 2>"$dir/image.log" &
image_pid=$!
pids+=("$image_pid")
for d in asctec urg; do wait_for " up connects 1 " $d 5 || fail "$d never came up on the first world: $(last_status $d)"; done

kill -TERM "$w1"
wait "$w1"
for d in asctec urg; do
  wait_for " down connects 1 .*disconnected 1" $d 3 || fail "$d did not report the first world gone: $(last_status $d)"
done

start_world w2
for d in asctec urg; do wait_for " up connects 2 " $d 5 || fail "$d did not connect to the new world: $(last_status $d)"; done
before=$(last_status urg | sed -E 's/.* published ([0-9]+) .*/\1/')
sleep 1.5
after=$(last_status urg | sed -E 's/.* published ([0-9]+) .*/\1/')
[ "$after" -ge $((before + 10)) ] || fail "the URG driver does not stream from the new world ($before then $after scans)"

kill -TERM "$image_pid"
wait "$image_pid"; rc=$?
[ "$rc" -eq 0 ] || fail "the image exited with status $rc"
grep -q "all loops joined" "$dir/image.log" || fail "the image did not join its loops"
echo "PASS"
