#!/usr/bin/env bash
# A failure during the work, not in the arguments, ends every replay tool with
# a clear message and a documented status, never an abort: a frame whose
# header claims a 100000 x 100000 image (OpenCV's imread throws on it: exit 70
# and one line "PROGRAM: internal error: ..." from hal::kit::run_main, where
# std::terminate aborted with 134 before), a frame truncated mid-way (exit 1,
# the file named), an output on a full disk (/dev/full: exit 1, the file named),
# a frame of another size than the calibration's (exit 1, the frame and both
# sizes named), and a camera that stops early (a warning naming the stream and
# its span); replay_hil, which serves an unusable frame black, says how many.
#   work_failures_test.sh BIN_DIR
set -u
bin="$1"
failures=0
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

"$bin/render_sequence" --name DS2 --out "$scratch/ds" --frames 60 --scale 0.5 >/dev/null 2>&1 ||
  { echo "FAIL: render_sequence could not make the dataset"; exit 1; }
frames="mav0/cam0/data"
fourth="$(ls "$scratch/ds/$frames" | sed -n 4p)"
cp -r "$scratch/ds" "$scratch/huge"
printf 'P5\n100000 100000\n255\n' >"$scratch/huge/$frames/$fourth"
cp -r "$scratch/ds" "$scratch/truncated"
truncate -s 300 "$scratch/truncated/$frames/$fourth"
# A frame of another size (from a render at a quarter of the size) in place of the fourth.
"$bin/render_sequence" --name DS2 --out "$scratch/quarter" --frames 2 --scale 0.25 >/dev/null 2>&1 ||
  { echo "FAIL: render_sequence could not make the small frame"; exit 1; }
cp -r "$scratch/ds" "$scratch/resized"
cp "$scratch/quarter/$frames/$(ls "$scratch/quarter/$frames" | head -1)" "$scratch/resized/$frames/$fourth"
# The camera's last 56 frames (and their rows) gone: it covers 0.15 s of about 3 s.
cp -r "$scratch/ds" "$scratch/short"
ls "$scratch/short/$frames" | tail -56 | while read -r f; do rm "$scratch/short/$frames/$f"; done
head -5 "$scratch/ds/mav0/cam0/data.csv" >"$scratch/short/mav0/cam0/data.csv"

# run PROGRAM WANT_STATUS PATTERN ARGS...: the status, and stderr matching PATTERN (grep -E).
run() {
  local prog="$1" want="$2" pattern="$3"; shift 3
  [ -x "$bin/$prog" ] || { echo "SKIP $prog (not built)"; return; }
  local err rc
  err="$(timeout 120 "$bin/$prog" "$@" 2>&1 >/dev/null)"; rc=$?
  if [ $rc -ne "$want" ]; then fail "$prog $*: exit $rc, expected $want: $err"; return; fi
  grep -Eq -- "$pattern" <<<"$err" || { fail "$prog $*: stderr does not match '$pattern': $err"; return; }
  echo "ok   $prog $* -> $rc: $(grep -E -- "$pattern" <<<"$err" | head -1 | head -c 160)"
}
# internal PROGRAM ARGS...: exit 70 and one line "PROGRAM: internal error: ...", the last.
internal() {
  local prog="$1"; shift
  [ -x "$bin/$prog" ] || { echo "SKIP $prog (not built)"; return; }
  local err rc
  err="$(timeout 120 "$bin/$prog" "$@" 2>&1 >/dev/null)"; rc=$?
  if [ $rc -ne 70 ]; then fail "$prog $*: exit $rc, expected 70: $err"; return; fi
  # Warnings may come first (this set's tracker0 stops early); the error is the last line, and one line.
  local last
  last="$(tail -1 <<<"$err")"
  case "$last" in
    "$prog: internal error: "*) ;;
    *) fail "$prog $*: the last line does not begin '$prog: internal error: ': $err"; return ;;
  esac
  [ "$(grep -c "internal error" <<<"$err")" -eq 1 ] || { fail "$prog $*: more than one error line: $err"; return; }
  echo "ok   $prog $* -> 70: $last"
}

internal vo_replay "$scratch/huge" --quiet
internal fusion_replay "$scratch/huge" --quiet
internal replay_hil "$scratch/huge" --quiet
run vo_replay 1 "cannot read image \(frame 3\)" "$scratch/truncated" --quiet
run fusion_replay 1 "cannot read image \(frame 3\)" "$scratch/truncated" --quiet
run vo_replay 1 "frame 3 is 188 x 120, the camera's calibration \(cam0/sensor.yaml\) 376 x 240" "$scratch/resized" --quiet
run replay_hil 0 "^replay_hil: warning: [0-9]+ captures served black, their recorded frame unusable \(first: .*$fourth: cannot read image\)" \
  "$scratch/truncated" --quiet
run vo_replay 1 "^vo_replay: /dev/full: write failed" "$scratch/ds" --quiet --out /dev/full
run fusion_replay 1 "^fusion_replay: /dev/full: write failed" "$scratch/ds" --quiet --out /dev/full
run fusion_replay 1 "^fusion_replay: cannot write /dev/full" "$scratch/ds" --quiet --report /dev/full
run vo_replay 0 "^vo_replay: warning: cam0 covers 0\.[12] s \(1000\.000\.\.1000\.150 s\)" "$scratch/short" --quiet
run fusion_replay 0 "^fusion_replay: warning: cam0 covers 0\.[12] s \(1000\.000\.\.1000\.150 s\)" "$scratch/short" --quiet
[ $failures -eq 0 ] && echo PASS || { echo "$failures FAILED"; exit 1; }
