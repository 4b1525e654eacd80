#!/usr/bin/env bash
# mav-sim-world: bad arguments exit 2 with the option named; once ready the
# device links point at pseudo-terminals and the start pose is the truth's;
# SIGTERM stops it with status 0, the links gone and the truth file written.
#   sim_world_main_test.sh MAV_SIM_WORLD
set -u
bin="$1"
fail() { echo "FAIL: $*"; exit 1; }
dir="$(mktemp -d "${TMPDIR:-/tmp}/mav-sim-world-test-XXXXXX")"
trap 'rm -rf "$dir"' EXIT

"$bin" --help | grep -q "not across the process boundary\|Not across the process boundary" || fail "--help does not say what stays in-process"
for args in "" "--link-dir $dir/l --bogus" "--link-dir $dir/l --seed -1" "--link-dir $dir/l --fault nothing@3" \
            "--link-dir $dir/l --fault laser-unplugged@x" "--link-dir $dir/l --start 1,2" "--link-dir $dir/l --start 50,2,0" \
            "--link-dir $dir/l --for 0"; do
  # shellcheck disable=SC2086
  err="$("$bin" $args 2>&1 >/dev/null)"; rc=$?
  [ "$rc" -eq 2 ] || fail "'$args': exit status $rc, not 2"
  grep -q "^mav-sim-world: " <<<"$err" || fail "'$args': no error message: $err"
done

"$bin" --link-dir "$dir/l" --start 4.5,3,90 --seed 7 --truth "$dir/truth.csv" >"$dir/out" 2>"$dir/err" &
pid=$!
for _ in $(seq 100); do grep -q "^mav-sim-world: ready $dir/l" "$dir/out" && break; sleep 0.05; done
grep -q "^mav-sim-world: ready $dir/l" "$dir/out" || { kill $pid; fail "not ready: $(cat "$dir/err")"; }
for dev in asctec urg; do
  target="$(readlink "$dir/l/$dev")" || fail "no link $dev"
  [ -c "$target" ] || fail "$dev points at $target, not a character device"
  case "$target" in /dev/pts/*) ;; *) fail "$dev points at $target, not a pty slave" ;; esac
done
sleep 0.5
kill -TERM $pid
wait $pid; rc=$?
[ "$rc" -eq 0 ] || fail "SIGTERM: exit status $rc: $(cat "$dir/err")"
[ -e "$dir/l/asctec" ] && fail "the asctec link outlived the world"
head -n 1 "$dir/truth.csv" | grep -qx "t,x,y,z,yaw,on_ground,motors_on,wall_contacts" || fail "truth header: $(head -n 1 "$dir/truth.csv")"
rows=$(($(wc -l <"$dir/truth.csv") - 1))
[ "$rows" -ge 4 ] || fail "only $rows truth rows in about 0.5 s at 10 Hz"
awk -F, 'NR == 2 { exit !($2 == 4.5 && $3 == 3 && $4 == 0 && $5 > 1.5707 && $5 < 1.5709 && $6 == 1 && $7 == 0) }' "$dir/truth.csv" ||
  fail "the first truth row is not the start pose on the floor: $(sed -n 2p "$dir/truth.csv")"
echo "PASS"
