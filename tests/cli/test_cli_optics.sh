#!/usr/bin/env bash
# hcsl optics sweep / report and hcsl patterns end to end: the shipped files run and write what
# docs/optics.md lists; bad input (a typo'd key, a missing file, a bad band, too many stripes)
# gives one clear error line and leaves no output directory behind.
# Usage: test_cli_optics.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$1
src=$2
work=$(mktemp -d)
source "$src/tests/cli/cli_checks.sh"
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }

# --- the shipped files run ---
"$hcsl" -q optics sweep "$src/scenes/optics/grating-lens-sweep.json" -o "$work/sweep" --no-plots >"$work/sweep.txt" || fail "sweep exit code"
for f in designs.csv curves.csv sweep.json summary.txt; do [ -s "$work/sweep/$f" ] || fail "sweep: $f missing"; done
[ "$(wc -l <"$work/sweep/designs.csv")" -eq 61 ] || fail "sweep: designs.csv should have 60 rows + header"
head -1 "$work/sweep/designs.csv" | grep -q "goal_fits,goal_span_mm" || fail "sweep: designs.csv header"
grep -q "60 designs, 10 fit the band" "$work/sweep.txt" || fail "sweep: summary line"
"$hcsl" optics report "$src/scenes/optics/thesis-projector.json" | grep -q "fits on the DMD" || fail "report"

"$hcsl" -q patterns "$src/scenes/optics/red-cyan-patterns.json" -o "$work/pat" >/dev/null || fail "patterns exit code"
[ "$(ls "$work/pat/dmd" | wc -l)" -eq 128 ] || fail "patterns: 128 frames expected"
[ "$(grep -vc '^#' "$work/pat/frames.txt")" -eq 128 ] || fail "patterns: frames.txt"
grep -q '"hcsl-capture"' "$work/pat/capture.json" || fail "patterns: capture.json skeleton"
python3 - "$work/pat/dmd/red_0000.png" <<'PY' || fail "patterns: frame size"
import struct, sys
d = open(sys.argv[1], "rb").read(33)
w, h = struct.unpack(">II", d[16:24])
sys.exit(0 if (w, h) == (912, 1140) else 1)
PY
"$hcsl" -q patterns "$src/scenes/optics/red-cyan-patterns.json" -o "$work/packed" --pack-24bit >/dev/null || fail "pack exit code"
[ "$(ls "$work/packed/dmd-24bit" | wc -l)" -eq 6 ] || fail "pack: 128 patterns need 6 video frames"
[ "$(grep -vc '^#' "$work/packed/video_frames.txt")" -eq 128 ] || fail "pack: video_frames.txt"
"$hcsl" patterns "$src/scenes/optics/red-cyan-patterns.json" --decode "$work/pat/dmd/red_0000.png" | grep -q "610" || fail "decode: band edge"

# hcsl optics bands: three dyes, four bands, a patterns file that hcsl patterns compiles.
"$hcsl" -q optics bands --design "$src/scenes/optics/thesis-projector.json" \
  --materials "$src/scenes/spectral/three-dyes-64.json" --bands 4 --lines-per-segment 16 \
  -o "$work/bands" >"$work/bands.txt" || fail "bands exit code"
for f in patterns.json pattern_sets.json band_design.json; do [ -s "$work/bands/$f" ] || fail "bands: $f missing"; done
grep -q "4 bands for 3 materials" "$work/bands.txt" || fail "bands: summary line"
"$hcsl" -q patterns "$work/bands/patterns.json" -o "$work/bands-pat" >/dev/null || fail "bands: patterns.json does not compile"
[ "$(ls "$work/bands-pat/dmd" | wc -l)" -eq 128 ] || fail "bands: 4 x 32 frames expected"

# --- bad input ---
expect_error() {
  local name=$1 pattern=$2
  shift 2
  local out="$work/out-$name"
  check_cli_error "$name" "$pattern" "$out" "$work" -- "$hcsl" -q "$@" -o "$out"
}
cp "$src/scenes/optics/thesis-projector.json" "$work/thesis-projector.json"
sed -e 's/"grating.grooves_per_mm"/"grating.groove_density"/' "$src/scenes/optics/grating-lens-sweep.json" >"$work/typo-sweep.json"
expect_error sweep-typo "groove_density.*names no key" optics sweep "$work/typo-sweep.json"
expect_error sweep-missing "no-such.json" optics sweep "$work/no-such.json"
sed -e 's/"focal_length_mm": 75/"focal_lenght_mm": 75/' "$src/scenes/optics/thesis-projector.json" >"$work/typo-projector.json"
sed -e 's/thesis-projector.json/typo-projector.json/' "$src/scenes/optics/red-cyan-patterns.json" >"$work/typo-patterns.json"
expect_error projector-typo "focal_lenght_mm.*focal_length_mm" patterns "$work/typo-patterns.json"
sed -e 's/"min_nm": 610/"min_nm": "610"/' "$src/scenes/optics/red-cyan-patterns.json" >"$work/band.json"
expect_error bad-band "min_nm.*number" patterns "$work/band.json"
sed -e 's/"stripes": 64/"stripes": 4000/' "$src/scenes/optics/red-cyan-patterns.json" >"$work/stripes.json"
expect_error too-many-stripes "4000 stripes need" patterns "$work/stripes.json"
cat >"$work/dyes.json" <<'JSON'
{ "materials": [
  { "name": "blue", "scattering_spectrum": [[380, 1], [500, 1], [510, 0], [800, 0]] },
  { "name": "red", "scattering_spectrum": [[380, 0], [570, 0], [580, 1], [800, 1]] } ] }
JSON
expect_error bands-j-lt-k "1 bands cannot separate 2 materials.*J >= K" optics bands \
  --design "$src/scenes/optics/thesis-projector.json" --materials "$work/dyes.json" --bands 1
expect_error bands-unknown-material "material 'green' is not a material of the file.*blue, red" optics bands \
  --design "$src/scenes/optics/thesis-projector.json" --materials "$work/dyes.json" --bands 2 --material green
sed -e 's/"scattering_spectrum"/"scatering_spectrum"/' "$work/dyes.json" >"$work/dyes-typo.json"
expect_error bands-typo "scatering_spectrum" optics bands \
  --design "$src/scenes/optics/thesis-projector.json" --materials "$work/dyes-typo.json" --bands 2

[ $failures -eq 0 ] && echo "all optics CLI checks passed"
exit $failures
