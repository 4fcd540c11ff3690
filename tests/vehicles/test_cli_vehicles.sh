#!/usr/bin/env bash
# hcsl dataset vehicles through the CLI: a small run gives the documented layout, the same seed
# gives the same bytes for 1 and 2 threads, and bad input exits non-zero with one clear error line
# and leaves nothing behind.
# Usage: test_cli_vehicles.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$1
src=$2
work=$(mktemp -d)
source "$src/tests/cli/cli_checks.sh"
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $1"; failures=$((failures + 1)); }

# --help reads well: names the kinds, the layout and an example.
help=$("$hcsl" dataset vehicles --help 2>&1) || fail "help: non-zero exit"
for word in --kind --counts --per-class --size --seed --snr-db --netd-mk --translate --occlusion \
  chips video composite dataset.json "Examples:"; do
  printf '%s' "$help" | grep -q -- "$word" || fail "help does not mention $word"
done

# A small data set.
"$hcsl" -q dataset vehicles --kind chips --counts 3,2,1 --size 32 --supersampling 1 --seed 5 \
  -o "$work/chips" >/dev/null || fail "small chips run failed"
[ -f "$work/chips/dataset.json" ] || fail "no dataset.json"
for spec in full_size_pickup:3 compact_sedan:2 mid_size_pickup:1; do
  cls=${spec%%:*} n=${spec##*:}
  got=$(ls "$work/chips/$cls" 2>/dev/null | grep -c "^${cls}_[0-9]\{4\}\.png$")
  [ "$got" -eq "$n" ] || fail "$cls: $got images, expected $n"
done
grep -q '"count_per_class": \[' "$work/chips/dataset.json" || fail "dataset.json lacks count_per_class"

# Determinism across thread counts, all three kinds.
for kind in chips video composite; do
  size=32; [ $kind = composite ] && size=64; [ $kind = video ] && size=16
  extra=""; [ $kind = video ] && extra="--frames-per-lap 8"
  [ $kind = composite ] && extra="--occlusion 0.2 --translate 4"
  for t in 1 2; do
    "$hcsl" -q --threads $t dataset vehicles --kind $kind --per-class 4 --size $size \
      --supersampling 1 --seed 9 $extra -o "$work/$kind-t$t" >/dev/null || fail "$kind t$t failed"
  done
  diff -r "$work/$kind-t1" "$work/$kind-t2" >/dev/null || fail "$kind: 1 and 2 threads differ"
done

# expect_error NAME REGEX ARGS...
expect_error() {
  local name=$1 pattern=$2
  shift 2
  local out="$work/err-$name"
  check_cli_error "$name" "$pattern" "$out" "$work" -- "$hcsl" -q dataset vehicles "$@" -o "$out"
}

expect_error unknown_kind '^hcsl: error: --kind: expected one of chips, video, composite, got movie$' --kind movie
expect_error zero_size '^hcsl: error: --size: expected a power of two from 8 to 4096, got 0$' --size 0
expect_error odd_size '^hcsl: error: --size: expected a power of two from 8 to 4096, got 48$' --size 48
expect_error short_counts '^hcsl: error: --counts: expected 3 comma-separated whole numbers .*got 196,86$' --counts 196,86
expect_error negative_count '^hcsl: error: --counts: expected 3 comma-separated whole numbers from 0 .*got 5,-1,3$' --counts 5,-1,3
expect_error text_counts '^hcsl: error: --counts: expected 3 comma-separated whole numbers .*got a,b,c$' --counts a,b,c
expect_error negative_per_class '^hcsl: error: --per-class: expected an integer from 1 to 1000000, got -3$' --per-class -3
expect_error empty_counts "^hcsl: error: --counts: expected 3 comma-separated whole numbers .*got ''$" --counts ''
expect_error both_counts 'either --counts or --per-class' --counts 1,2,3 --per-class 4
expect_error occlusion_on_chips '^hcsl: error: --occlusion: applies to composites only' --occlusion 0.3
expect_error too_much_occlusion '^hcsl: error: --occlusion: expected a number in \[0, 0.9\], got 1.5$' --kind composite --occlusion 1.5
expect_error tiny_pixels 'too small for a .* m vehicle' --pixel-m 0.05

# An existing result is not replaced without --overwrite.
stderr=$("$hcsl" -q dataset vehicles --counts 1,1,1 --size 32 -o "$work/chips" 2>&1 >/dev/null) &&
  fail "overwrote without --overwrite"
printf '%s' "$stderr" | grep -q 'already exists; pass --overwrite' || fail "existing output: $stderr"
[ -f "$work/chips/full_size_pickup/full_size_pickup_0002.png" ] || fail "existing output damaged"

if [ $failures -ne 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "all vehicle CLI checks passed"
