#!/usr/bin/env bash
# hcsl reconstruct unmixes a spectral capture by default (one density grid per material),
# --no-unmix keeps the per-set volumes, --unmix with J < K is refused with the reason and leaves
# nothing behind, and calibrate-response recovers the capture's responses.
# Usage: test_cli_unmixing.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$1
src=$2
work=$(mktemp -d)
source "$src/tests/cli/cli_checks.sh"
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }

"$hcsl" -q simulate "$src/scenes/thesis/red-c-cyan-v-32.json" -o "$work/cap" --no-noise \
  --no-attenuation >/dev/null || fail "simulate"
grep -q '"material_responses"' "$work/cap/capture.json" || fail "the capture carries no responses"
out=$("$hcsl" -q reconstruct "$work/cap" -o "$work/rec") || fail "reconstruct"
echo "$out" | grep -q "unmixed 2 materials from 2 sets" || fail "not unmixed: $out"
for f in volume.vdb reconstruction.json evaluation.json red/slices_x.png cyan/slices_x.png; do
  [ -s "$work/rec/$f" ] || fail "reconstruct did not write $f"
done
grep -q '"condition_number"' "$work/rec/reconstruction.json" || fail "no condition number"
ev=$("$hcsl" -q evaluate "$work/rec/volume.vdb" --grid red --truth "$work/cap/truth.vdb" --truth-grid red) ||
  fail "evaluate red"
echo "$ev" | grep -Eq "relative L2 +[0-9.]+e-0[3-9]" || fail "red not within 1e-2: $ev"
per_set=$("$hcsl" -q reconstruct "$work/cap" -o "$work/rec-sets" --no-unmix) || fail "--no-unmix"
echo "$per_set" | grep -q "set 'cyan'" || fail "--no-unmix: no per-set volumes: $per_set"
check_cli_error "unmix with J < K" "1 pattern sets cannot separate 2 materials" "$work/rec-one" "$work" -- \
  "$hcsl" -q reconstruct "$work/cap" -o "$work/rec-one" --unmix --set red
cal=$("$hcsl" -q calibrate-response "$work/cap" --reference "$work/cap/truth.vdb" -o "$work/r.json") ||
  fail "calibrate-response"
[ -s "$work/r.json" ] || fail "calibrate-response -o"
echo "$cal" | grep -q "cyan" || fail "calibrate-response table: $cal"
[ $failures -eq 0 ] && echo "all unmixing CLI checks passed"
exit $failures
