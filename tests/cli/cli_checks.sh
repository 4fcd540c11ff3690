# Shared by the CLI test scripts (source it): one bad-input check.
#   check_cli_error NAME REGEX OUT_PATH WORK_DIR -- COMMAND [ARGS...]
# runs COMMAND and requires: a non-zero exit, exactly one stderr line (any number with
# ANY_LINES=1, for CLI11's own parse errors), a message matching REGEX, nothing at OUT_PATH and
# no temporary siblings in WORK_DIR. Prints "ok"/"FAIL" and counts failures in $failures.
check_cli_error() {
  local name=$1 pattern=$2 out=$3 work_dir=$4
  shift 5
  local stderr rc problems=""
  stderr=$("$@" 2>&1 >/dev/null)
  rc=$?
  [ $rc -ne 0 ] || problems+=" exit code 0;"
  [ "${ANY_LINES:-0}" = 1 ] || [ "$(printf '%s\n' "$stderr" | grep -c .)" -eq 1 ] || problems+=" not exactly one line;"
  printf '%s' "$stderr" | grep -Eq -- "$pattern" || problems+=" message does not match /$pattern/;"
  [ ! -e "$out" ] || problems+=" output left behind;"
  if ls -a "$work_dir" | grep -q '\.tmp-'; then problems+=" temporary files left behind;"; fi
  if [ -n "$problems" ]; then
    echo "FAIL $name:$problems"
    echo "  stderr: $stderr"
    failures=$((failures + 1))
  else
    echo "ok   $name: $stderr"
  fi
}
