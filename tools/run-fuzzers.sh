#!/usr/bin/env bash
# Runs every libFuzzer target of `make fuzz` (build-fuzz/bin/fuzz_*) for SECONDS each, one
# after the other, starting from its seed corpus tests/fuzz/corpus/<target>/ (left untouched: new
# inputs go to a scratch corpus). Limits: -rss_limit_mb=2048 (2 GB), -timeout=1 (an input that
# runs over 1 s is a failure), -max_len per target (below), leak detection on.
# Prints per target: executions, executions/s, peak RSS, final corpus size; exits 1 when any
# target crashed, leaked, hung, ran out of memory or did not run (its log and reproducer are
# kept in $FUZZ_ARTIFACTS).
#
#   tools/run-fuzzers.sh SECONDS [TARGET...]      e.g. tools/run-fuzzers.sh 20 (CI), ... 60 config
# Environment: FUZZ_BUILD (build-fuzz), FUZZ_RUNS (stop a target after this many executions,
# default: only the time limit), FUZZ_ARTIFACTS (logs and reproducers, default
# $FUZZ_BUILD/fuzz-artifacts), FUZZ_KEEP_CORPUS (a folder to keep each grown corpus in),
# FUZZ_KNOWN_OPEN (targets with a known, open bug: their failures are reported as KNOWN OPEN
# and do not fail the run; the reproducers are in tests/fuzz/open-reproducers/).
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
  echo "usage: tools/run-fuzzers.sh SECONDS [TARGET...] (targets: ${all_targets[*]})" >&2
  exit 2
}

all_targets=(config capture scene png exr idx csv vdb)
# Longest input per target: a few times the largest seed, small enough to stay fast.
declare -A max_len=([config]=4096 [capture]=12288 [scene]=8192 [png]=4096 [exr]=4096
                    [idx]=2048 [csv]=4096 [vdb]=24576)

[ $# -ge 1 ] || usage
seconds=$1
shift
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "run-fuzzers: SECONDS must be a positive integer, got '$seconds'" >&2; usage; }
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  [ -n "${max_len[$t]:-}" ] || { echo "run-fuzzers: unknown target '$t'" >&2; usage; }
done

build=${FUZZ_BUILD:-build-fuzz}
artifacts=${FUZZ_ARTIFACTS:-$build/fuzz-artifacts}
mkdir -p "$artifacts"
scratch=$(mktemp -d "${TMPDIR:-/tmp}/hcsl-run-fuzzers.XXXXXX")
trap 'rm -rf "$scratch"' EXIT

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

stat() {  # stat NAME LOG: the value of libFuzzer's final "stat::NAME: V" line
  sed -n "s/^stat::$1: *//p" "$2" | tail -1
}

failed=()
printf '%-8s %12s %10s %9s %16s %s\n' target execs 'exec/s' 'rss_MB' corpus result
for t in "${targets[@]}"; do
  bin=$build/bin/fuzz_$t
  seeds=tests/fuzz/corpus/$t
  log=$artifacts/$t.log
  if [ ! -x "$bin" ] || [ ! -d "$seeds" ]; then
    printf '%-8s %12s %10s %9s %16s %s\n' "$t" - - - - "MISSING ($bin or $seeds; run make fuzz)"
    failed+=("$t")
    continue
  fi
  work=$scratch/$t
  mkdir -p "$work"
  runs=()
  [ -z "${FUZZ_RUNS:-}" ] || runs=(-runs="$FUZZ_RUNS")
  set +e
  "$bin" -max_total_time="$seconds" "${runs[@]}" -rss_limit_mb=2048 -malloc_limit_mb=2048 \
    -timeout=1 -max_len="${max_len[$t]}" -detect_leaks=1 -print_final_stats=1 \
    -artifact_prefix="$artifacts/$t-" "$work" "$seeds" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(stat number_of_executed_units "$log")
  rate=$(stat average_exec_per_sec "$log")
  rss=$(stat peak_rss_mb "$log")
  corpus=$(grep -o 'corp: [0-9]*/[0-9a-zA-Z]*' "$log" | tail -1 | cut -d' ' -f2)
  result=ok
  if [ $rc -ne 0 ]; then
    reason=$(grep -m1 -oE 'ERROR: (libFuzzer|AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer): [a-zA-Z-]+|runtime error|ALARM: working on the last Unit for [0-9]+ seconds|out-of-memory|deadly signal|fuzz harness: [^:]*' "$log" || true)
    if [[ " ${FUZZ_KNOWN_OPEN:-} " == *" $t "* ]]; then
      result="KNOWN OPEN (exit $rc: ${reason:-see log}; log $log)"
    else
      result="FAILED (exit $rc: ${reason:-see log}; log $log)"
      failed+=("$t")
    fi
  fi
  printf '%-8s %12s %10s %9s %16s %s\n' "$t" "${execs:--}" "${rate:--}" "${rss:--}" "${corpus:--}" "$result"
  if [ -n "${FUZZ_KEEP_CORPUS:-}" ]; then
    mkdir -p "$FUZZ_KEEP_CORPUS/$t"
    cp -n "$work"/* "$FUZZ_KEEP_CORPUS/$t"/ 2>/dev/null || true
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "run-fuzzers: FAILED: ${failed[*]} (reproducers: $artifacts/<target>-crash-*|leak-*|timeout-*|oom-*)" >&2
  exit 1
fi
echo "run-fuzzers: ${#targets[@]} targets, ${seconds} s each: no crash, leak, timeout or OOM"
