#!/usr/bin/env bash
# The commands the READMEs show are commands the programs take: for every
# command line in a README's code blocks (continuation lines joined, the
# comment after '#' dropped) whose program is ours (scripts/X, build/host/bin/X,
# inspection-mav):
#   - the program exists (the script is executable, the binary is built);
#   - every --option on the line is one its --help names;
#   - every file of the tree the line names (firmware/..., docs/...) exists;
#   - for scripts/build its target, for mav-catalog its verb, is one the help names;
#   - ctest -R NAME selects at least one test of the host tree.
# Words in capitals (MISSION, DIR, DATASET) and <placeholders> are the reader's.
# Nothing is run but --help, so the check costs seconds; the commands'
# behaviour is the business of each program's own tests.
#   readme_commands_test.sh SOURCE_DIR BIN_DIR HOST_BUILD_DIR
set -u
src="$1" bin="$2" host_build="$3"
failures=0 checked=0
fail() { echo "FAIL: $1: $2"; failures=$((failures + 1)); }

declare -A help_of
help_for() { # program path -> its --help text (cached); empty and a failure if it has none
  local prog="$1"
  if [ -z "${help_of[$prog]+x}" ]; then
    help_of[$prog]="$(MAV_BIN="$bin" timeout 30 "$prog" --help 2>&1)" || help_of[$prog]=""
  fi
  printf '%s' "${help_of[$prog]}"
}

check_line() { # README, command line
  local readme="$1" line="$2"
  read -r -a words <<<"$line"
  [ "${#words[@]}" -gt 0 ] || return
  local first="${words[0]}" prog=""
  case "$first" in
    scripts/*) prog="$src/$first" ;;
    build/host/bin/*) prog="$bin/${first#build/host/bin/}" ;;
    inspection-mav) prog="$bin/inspection-mav" ;;
    ctest)
      local i
      for ((i = 1; i < ${#words[@]}; i++)); do
        if [ "${words[$i]}" = "-R" ] && [ $((i + 1)) -lt ${#words[@]} ]; then
          local name="${words[$((i + 1))]}"
          checked=$((checked + 1))
          ctest --test-dir "$host_build" -N -R "$name" 2>/dev/null | grep -q 'Total Tests: [1-9]' ||
            fail "$readme" "'$line': ctest -R $name selects no test"
        fi
      done
      return ;;
    *) return ;;
  esac
  checked=$((checked + 1))
  [ -x "$prog" ] || { fail "$readme" "'$line': no program $prog"; return; }
  local help
  help="$(help_for "$prog")"
  [ -n "$help" ] || { fail "$readme" "'$line': $first --help prints nothing or fails"; return; }
  local w opt k=0
  for w in "${words[@]:1}"; do
    k=$((k + 1))
    w="${w#[}"; w="${w%]}"; w="${w%]...}"; w="${w%...}"; w="${w%]}"
    case "$w" in
      --*)
        opt="${w%%=*}"; opt="${opt%%|*}"; opt="${opt%%[}"
        [ "$opt" = "--" ] && continue
        grep -qE -- "(^|[^a-zA-Z0-9-])$opt([^a-zA-Z0-9-]|$)" <<<"$help" || fail "$readme" "'$line': $first does not name $opt in its --help"
        ;;
      firmware/*|docs/*|image/*|tests/*)
        [ -e "$src/$w" ] || fail "$readme" "'$line': $w is not in the tree"
        ;;
    esac
    if [ $k -eq 1 ] && [ "$first" = scripts/build ] && [[ "$w" =~ ^[a-z]+$ ]]; then
      grep -qE "scripts/build $w( |$)" <<<"$help" || fail "$readme" "'$line': scripts/build has no target $w"
    fi
    if [ $k -eq 2 ] && [ "${first##*/}" = mav-catalog ] && [[ "$w" =~ ^[a-z]+$ ]]; then
      grep -qw -- "$w" <<<"$help" || fail "$readme" "'$line': mav-catalog has no verb $w"
    fi
  done
}

while IFS= read -r readme; do
  rel="${readme#$src/}"
  in_block=0 pending=""
  while IFS= read -r raw || [ -n "$raw" ]; do
    if [[ "$raw" =~ ^\`\`\` ]]; then
      in_block=$((1 - in_block)); pending=""; continue
    fi
    [ $in_block -eq 1 ] || continue
    text="${raw%%#*}"   # the comment is the reader's
    if [[ "$raw" =~ \\[[:space:]]*$ ]] || [[ "$text" =~ \\[[:space:]]*$ ]]; then
      pending+="${text%\\*} "
      continue
    fi
    # one command at a time: a && b, a; b, a | b
    while IFS= read -r cmd; do check_line "$rel" "$cmd"; done < <(sed -E 's/(&&|\|\||;|\|)/\n/g' <<<"$pending$text")
    pending=""
  done <"$readme"
done < <(find "$src" -name README.md -not -path "$src/build/*" -not -path "*/.git/*" | sort)

echo "readme commands: $checked checked, $failures failed"
[ "$checked" -gt 10 ] || { echo "FAIL: only $checked commands found: the extraction is broken"; exit 1; }
[ $failures -eq 0 ]
