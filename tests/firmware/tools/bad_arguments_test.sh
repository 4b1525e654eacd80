#!/usr/bin/env bash
# Every program refuses bad arguments with a message and a plain exit status
# (2 for arguments, 1 for an input it cannot use), never an abort, a crash or
# silence: unknown options, malformed numbers, missing values, files that are
# not there or not files. `expect` checks the status and that there is a
# message; `refuse` (programs on hal/kit/command_line) that the one line names
# the option.
#   bad_arguments_test.sh BIN_DIR MISSIONS_DIR
set -u
bin="$1"
missions="$2"
failures=0
# A folder that is not there, made fresh for this run: a fixed path such as
# /nonexistent is only absent until some program (or an old build of one)
# creates it, and then every test of "refused before any work" passes or
# fails by accident.
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
absent="$scratch/absent"
# expect PROGRAM EXPECTED_STATUS ARGS...
expect() {
  local prog="$1" want="$2"; shift 2
  [ -x "$bin/$prog" ] || { echo "SKIP $prog (not built)"; return; }
  local err rc
  err="$(timeout 60 "$bin/$prog" "$@" 2>&1 >/dev/null)"; rc=$?
  if [ $rc -ne "$want" ]; then
    echo "FAIL: $prog $*: exit $rc, expected $want: $err"; failures=$((failures + 1)); return
  fi
  if [ -z "$err" ]; then
    echo "FAIL: $prog $*: exit $rc without a message"; failures=$((failures + 1)); return
  fi
  echo "ok   $prog $* -> $rc: $(head -c 120 <<<"$err" | head -1)"
}
# refuse PROGRAM OPTION ARGS...: a program on hal/kit/command_line refuses
# with exit 2 and one line "PROGRAM: OPTION: why ..." that names the option.
refuse() {
  local prog="$1" opt="$2"; shift 2
  [ -x "$bin/$prog" ] || { echo "SKIP $prog (not built)"; return; }
  local err rc
  err="$(timeout 60 "$bin/$prog" "$@" 2>&1 >/dev/null)"; rc=$?
  if [ $rc -ne 2 ]; then
    echo "FAIL: $prog $*: exit $rc, expected 2: $err"; failures=$((failures + 1)); return
  fi
  case "$err" in
    "$prog: $opt: "*) ;;
    *) echo "FAIL: $prog $*: the message does not begin '$prog: $opt: ': $err"; failures=$((failures + 1)); return ;;
  esac
  if [ "$(wc -l <<<"$err")" -ne 1 ]; then
    echo "FAIL: $prog $*: more than one line: $err"; failures=$((failures + 1)); return
  fi
  echo "ok   $prog $* -> 2: $err"
}
refuse inspection-mav --bogus --bogus
refuse inspection-mav --run-for --run-for abc
refuse inspection-mav --run-for --run-for
refuse inspection-mav --start-pose --start-pose 1,x,3
refuse inspection-mav --start-pose --start-pose 1,2
refuse inspection-mav --gcs-system-id --gcs udp:127.0.0.1 --gcs-system-id 0
refuse inspection-mav --gcs-system-id --gcs udp:127.0.0.1 --gcs-system-id 251
refuse inspection-mav --gcs-system-id --no-devices --gcs-system-id 2
refuse inspection-mav --status-period --status-period -1
refuse inspection-mav --check-timeout --check --check-timeout abc
refuse inspection-mav --require --require asctec,lidar
refuse inspection-mav --log --no-devices --log $absent/estimator.log
refuse inspection-mav --log --no-devices --log /tmp
refuse inspection-mav --start --start
refuse inspection-mav --check --check --no-devices
refuse inspection-mav --gcs-key --gcs-key /tmp/key
refuse inspection-mav --no-devices --no-devices=yes
refuse inspection-mav --catalog --no-devices --catalog /tmp/mav-bad-args-catalog
refuse inspection-mav --catalog --no-devices --camera-calibration vehicle --catalog $absent/deeper/catalog
refuse inspection-mav --catalog --no-devices --camera-calibration vehicle --catalog /etc/passwd
expect inspection-mav 2 --no-devices --mission /dev/zero
expect inspection-mav 2 --no-devices --mission /tmp
expect inspection-mav 2 --no-devices --mission $absent.json
expect inspection-mav 2 --vehicle $absent.yaml
refuse fusion_replay DATASET
refuse fusion_replay --bogus --bogus
refuse fusion_replay --max-frames /tmp --max-frames abc
refuse fusion_replay --max-frames /tmp --max-frames -5
refuse fusion_replay --camera-noise /tmp --camera-noise 1,2
refuse fusion_replay --camera-noise /tmp --camera-noise 1,2,3,4
refuse fusion_replay --laser-noise /tmp --laser-noise 0,1,1
refuse fusion_replay --log /tmp --log $absent/estimator.elog
refuse fusion_replay --no-laser /tmp --no-laser --no-laser
refuse fusion_replay --odometer-cache /tmp --odometer-cache
refuse fusion_replay --odometer-out /tmp --odometer-out $absent/vo.tum
expect fusion_replay 1 $absent
expect fusion_replay 1 /tmp
refuse vo_replay --bogus --bogus
refuse vo_replay --frames /tmp --frames abc
refuse vo_replay --frames /tmp --frames -5
refuse vo_replay --frames /tmp --frames 0
refuse vo_replay DATASET
refuse vo_replay --out /tmp --out $absent/estimate.tum
refuse vo_replay --plot /tmp --plot /tmp
refuse vo_replay --tilt /tmp --tilt sideways
refuse vo_replay --attitude /tmp --attitude vicon
expect vo_replay 1 $absent
refuse render_sequence --name
refuse render_sequence --bogus --name DS2 --out /tmp/x --bogus 1
refuse render_sequence --frames --name DS2 --out /tmp/x --frames abc
refuse render_sequence --frames --name DS2 --out /tmp/x --frames -3
refuse render_sequence --name --name DS9 --out /tmp/x
refuse render_sequence --out --name DS2 --out $absent/x
refuse render_sequence --vignetting --name DS2 --out /tmp/x --vignetting 2
refuse render_sequence --seed --name DS2 --out /tmp/x --seed 1.5
refuse render_sequence --streams --name DS2 --out /tmp/x --streams scan0,nothing
refuse render_sequence --frames --name DS2 --out /tmp/x --frames
refuse replay_hil DATASET
refuse replay_hil --bogus --bogus
refuse replay_hil /tmp $absent /tmp
refuse replay_hil --no-camera /tmp --no-camera=1
expect replay_hil 1 $absent
refuse fly MISSION
refuse fly --bogus --bogus
expect fly 2 $absent.json
expect fly 2 /dev/zero
refuse fly --seed "$missions/hold_survey.json" --seed abc
refuse fly --fault "$missions/hold_survey.json" --fault nothing@3
refuse fly --fault "$missions/hold_survey.json" --fault laser-unplugged@x
refuse fly --duration "$missions/hold_survey.json" --duration
refuse fly --duration "$missions/hold_survey.json" --duration -5
refuse fly --out "$missions/hold_survey.json" --out /proc/no-such-dir
refuse fly --out "$missions/hold_survey.json" --out $absent/report
refuse fly --catalog "$missions/hold_survey.json" --catalog $absent/catalog
refuse fly --catalog "$missions/hold_survey.json" --no-camera --catalog /tmp
refuse fly "$missions/hold_survey.json" "$missions/hold_survey.json" "$missions/hold_survey.json"
refuse fly_sim --bogus --bogus
refuse fly_sim --seed "$missions/hold_survey.json" --seed abc
refuse fly_sim MISSION
refuse fly_sim --estimator "$missions/hold_survey.json" --estimator ekf
refuse fly_sim --fault "$missions/hold_survey.json" --fault nothing@3
refuse fly_sim --fault "$missions/hold_survey.json" --fault height-lost@nan
refuse fly_sim --fault "$missions/hold_survey.json" --estimator truth --fault laser-unplugged@3
refuse fly_sim --out "$missions/hold_survey.json" --out $absent/dir
refuse fly_sim --out "$missions/hold_survey.json" --out "$missions/hold_survey.json/out"
refuse mav-sim-world --link-dir
refuse mav-sim-world --bogus --link-dir /tmp/mav-bad-args --bogus
refuse mav-sim-world --seed --link-dir /tmp/mav-bad-args --seed abc
refuse mav-sim-world --for --link-dir /tmp/mav-bad-args --for -1
refuse mav-sim-world --fault --link-dir /tmp/mav-bad-args --fault laser-unplugged
refuse mav-sim-world --fault --link-dir /tmp/mav-bad-args --fault nothing@3
refuse mav-sim-world --start --link-dir /tmp/mav-bad-args --start 1,2
refuse mav-sim-world --start --link-dir /tmp/mav-bad-args --start 50,2,0
refuse mav-sim-world --link-dir --link-dir $absent/links
refuse mav-sim-world --truth --link-dir /tmp/mav-bad-args --truth $absent/truth.csv
refuse mav-device-emulators --urg
refuse mav-device-emulators --asctec --urg /tmp/mav-bad-args-urg
refuse mav-device-emulators --height --urg /tmp/mav-bad-args-urg --asctec /tmp/mav-bad-args-asctec --height 7
refuse mav-device-emulators --height --urg /tmp/mav-bad-args-urg --asctec /tmp/mav-bad-args-asctec --height abc
refuse mav-device-emulators --urg --urg $absent/urg --asctec /tmp/mav-bad-args-asctec
refuse mav-device-emulators --bogus --urg /tmp/mav-bad-args-urg --asctec /tmp/mav-bad-args-asctec --bogus
refuse mav-hw-check --bogus --bogus
refuse mav-hw-check --can --can
refuse mav-hw-check --usb --usb 12:34x
refuse mav-hw-check --usb --usb 12345:1
refuse mav-hw-check --usb --usb 0403
refuse hil_tables --bogus --bogus
refuse hil_tables --seeds --seeds abc
refuse hil_tables --seeds --seeds 0
refuse hil_tables --jobs --jobs
refuse hil_tables --rows --rows nosuchrow
refuse hil_tables --rows --rows nominal,nosuchrow
refuse hil_tables --csv --csv $absent/flights.csv
refuse hil_tables --md --md /tmp
refuse hil_tables --trace --trace $absent/traces
refuse hil_tables --camera-noise --camera-noise 1,2
refuse hil_tables --camera-noise --camera-noise 0,0.05,0
refuse hil_tables --camera-noise --camera-noise 0.1,0.05,0,,0.3
refuse hil_tables --laser-max-speed --laser-max-speed 0
refuse hil_tables --laser-max-speed --laser-max-speed fast
expect hil_tables 1 --mission $absent.json
expect hil_tables 1 --mission /tmp
refuse mav-catalog DIR
refuse mav-catalog COMMAND /tmp
refuse mav-catalog COMMAND /tmp bogus
refuse mav-catalog near /tmp near 1 2 3
refuse mav-catalog near /tmp near 1 2 3 abc
refuse mav-catalog near /tmp near 1 2 3 -1
refuse mav-catalog covers /tmp covers 1 nan
refuse mav-catalog --vehicle /tmp covers 1 2 --vehicle $absent.yaml
refuse mav-catalog --bogus /tmp list --bogus
refuse mav-catalog revisit /tmp revisit 1.5 --out /tmp/mav-bad-args.json
refuse mav-catalog --out /tmp revisit 1 --out $absent/revisit.json
refuse mav-catalog --out /tmp list --out /tmp/mav-bad-args.json
refuse mav-catalog --standoff /tmp revisit 1 --out /tmp/mav-bad-args.json --standoff 0
expect mav-catalog 1 $absent list
expect mav-catalog 1 /tmp list
[ $failures -eq 0 ] && echo PASS || { echo "$failures FAILED"; exit 1; }
