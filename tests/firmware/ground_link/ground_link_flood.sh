#!/usr/bin/env bash
# A measurement, not a test (docs/benchmarks.md, "Ground link under a flood"):
# what a flood of garbage datagrams on the ground link's UDP port costs the
# flight image. Runs inspection-mav --no-devices with --gcs twice for SECONDS:
# quiet, then with a sender (python3) firing random datagrams of BYTES at the
# link's port as fast as it can. Prints for each run the control and
# estimation loops' timing (their final status lines), the ground link's
# counters (datagrams and bytes read: the per-step cap's share of the flood)
# and the image's CPU time (GNU time). The sender shares the machine's cores.
#   ground_link_flood.sh INSPECTION_MAV [SECONDS (20)] [BYTES (512)]
set -euo pipefail
image="${1:?usage: ground_link_flood.sh INSPECTION_MAV [SECONDS] [BYTES]}"
seconds="${2:-20}"
bytes="${3:-512}"
dir="$(mktemp -d "${TMPDIR:-/tmp}/mav-flood-XXXXXX")"
trap 'rm -rf "$dir"' EXIT
free_port() { python3 -c 'import socket; s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

run() {  # run NAME FLOOD(0|1)
  local name="$1" flood="$2" port sink
  port="$(free_port)"
  sink="$(free_port)"  # the "ground station": nobody listens, the telemetry goes nowhere
  /usr/bin/time -f "%U %S %e" -o "$dir/$name.time" "$image" --no-devices --status-period 0 --run-for "$seconds" \
    --gcs "udp:127.0.0.1:$sink" --gcs-local-port "$port" 2>"$dir/$name.log" &
  local image_pid=$!
  local flood_pid=""
  if [ "$flood" -eq 1 ]; then
    python3 - "$port" "$bytes" "$((seconds - 2))" >"$dir/$name.flood" <<'PY' &
import os, socket, sys, time
port, size, dur = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
time.sleep(1.0)
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
junk = [os.urandom(size) for _ in range(64)]
n, t0 = 0, time.monotonic()
while time.monotonic() - t0 < dur:
    for j in junk:
        try:
            s.sendto(j, ("127.0.0.1", port))
            n += 1
        except OSError:
            pass
el = time.monotonic() - t0
print(f"flood: {n} datagrams of {size} B in {el:.1f} s: {n / el:.0f}/s, {n * size / el / 1e6:.1f} MB/s")
PY
    flood_pid=$!
  fi
  wait "$image_pid" || true
  [ -z "$flood_pid" ] || wait "$flood_pid" || true
  read -r user sys wall <"$dir/$name.time"
  echo "== $name: image CPU user ${user} s sys ${sys} s over ${wall} s"
  [ "$flood" -eq 0 ] || cat "$dir/$name.flood"
  grep -E "^inspection-mav: (loop (control|estimation)|ground link:)" "$dir/$name.log" | tail -n 3
}
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
run quiet 0
run flood 1
echo "machine after: load average $(cut -d' ' -f1-3 /proc/loadavg)"
