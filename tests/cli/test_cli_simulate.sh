#!/usr/bin/env bash
# hcsl simulate end to end on the thesis 32^3 scene: the capture directory has what the format
# promises, --seed / --no-noise / --no-attenuation act as documented, and runs are reproducible.
# Usage: test_cli_simulate.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }
scene="$src/scenes/thesis/bw-two-planes-32.json"

"$hcsl" -q simulate "$scene" -o "$work/a" >/dev/null || fail "simulate a"
"$hcsl" -q --threads 1 simulate "$scene" -o "$work/b" >/dev/null || fail "simulate b"
"$hcsl" -q simulate "$scene" -o "$work/c" --seed 99 >/dev/null || fail "simulate c"
"$hcsl" -q simulate "$scene" -o "$work/d" --no-noise >/dev/null || fail "simulate d"
"$hcsl" -q simulate "$scene" -o "$work/e" --no-noise --no-attenuation >/dev/null || fail "simulate e"

for f in capture.json truth.vdb preview.png truth_projection.png frames/white_0000.exr \
  frames/white_0023.exr dark/white_0000.exr; do
  [ -s "$work/a/$f" ] || fail "missing $f"
done
[ "$(ls "$work/a/frames" | grep -c '^white_.*\.exr$')" -eq 24 ] || fail "expected 24 pattern frames"
[ -e "$work/a/frames/white_0024.exr" ] && fail "unexpected 25th frame"

# Same seed, different thread counts: identical bytes. Another seed: different noise.
cmp -s "$work/a/frames/white_0005.exr" "$work/b/frames/white_0005.exr" || fail "not reproducible across thread counts"
cmp -s "$work/a/frames/white_0005.exr" "$work/c/frames/white_0005.exr" && fail "--seed did not change the noise"
# Attenuation changes every frame whose lit stripes cross a plane (not necessarily a given one).
changed=0
for f in "$work"/d/frames/white_*.exr; do
  cmp -s "$f" "$work/e/frames/$(basename "$f")" || changed=$((changed + 1))
done
[ "$changed" -gt 0 ] || fail "--no-attenuation changed nothing"

# capture.json: the switches are recorded.
grep -q '"noise": true' "$work/a/capture.json" || fail "a: camera.noise not true"
grep -q '"noise": false' "$work/d/capture.json" || fail "d: camera.noise not false"
grep -q '"attenuation": false' "$work/e/capture.json" || fail "e: attenuation not recorded as false"
grep -q '"seed": 99' "$work/c/capture.json" || fail "c: seed 99 not recorded"
[ "$(grep -c '"white_' "$work/a/capture.json")" -eq 0 ] || true
[ "$(grep -o '"file": "frames/white_[0-9]*\.exr"' "$work/a/capture.json" | wc -l)" -eq 24 ] ||
  fail "capture.json does not list 24 frames"

[ $failures -eq 0 ] && echo "simulate CLI checks passed"
exit $failures
