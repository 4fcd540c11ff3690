#!/usr/bin/env bash
# hcsl reconstruct / evaluate end to end, and bad captures: each gives one clear error line and
# leaves no output directory behind. Usage: test_cli_reconstruct.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$1
src=$2
work=$(mktemp -d)
source "$src/tests/cli/cli_checks.sh"
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }

"$hcsl" -q simulate "$src/scenes/thesis/bw-two-planes-32.json" -o "$work/cap" --no-noise \
  --no-attenuation >/dev/null || fail "simulate"
out=$("$hcsl" -q reconstruct "$work/cap" -o "$work/rec") || fail "reconstruct"
for f in volume.vdb reconstruction.json evaluation.json slices_x.png slices_y.png slices_z.png \
  mip_x.png view3d.png; do
  [ -s "$work/rec/$f" ] || fail "reconstruct did not write $f"
done
echo "$out" | grep -Eq "relative L2 +[0-9.]+e-0[5-9]" || fail "noise-free L1 error not below 1e-4: $out"
ev=$("$hcsl" -q evaluate "$work/rec/volume.vdb" --truth "$work/cap/truth.vdb" --json "$work/ev.json") ||
  fail "evaluate"
echo "$ev" | grep -q "plane 2" || fail "evaluate table lacks the planes: $ev"
[ -s "$work/ev.json" ] || fail "evaluate --json"
ls_out=$("$hcsl" -q reconstruct "$work/cap" -o "$work/rec-ls" --solver ls) || fail "reconstruct --solver ls"
echo "$ls_out" | grep -Eq "relative L2 +0\.[3-9]" || fail "least squares should fail (error > 0.3): $ls_out"

# A calibrated (v2) capture through the constrained whole-volume L1 (eq. 11 by PDHG, one ball per
# superpixel; noise-free: the balls have radius 0, started from the penalised solution).
"$hcsl" -q simulate "$src/scenes/bench/dove-45-32.json" -o "$work/cap-dove" --no-noise \
  >/dev/null || fail "simulate dove-45-32"
con_out=$("$hcsl" -q reconstruct "$work/cap-dove" -o "$work/rec-dove" --solver l1-constrained) ||
  fail "reconstruct --solver l1-constrained"
echo "$con_out" | grep -Eq "relative L2 +[0-9.]+e-0[4-9]" ||
  fail "l1-constrained on the noise-free Dove-45 capture: error not below 1e-3: $con_out"

# expect_error NAME CAPTURE_DIR REGEX
expect_error() {
  local name=$1 cap=$2 pattern=$3
  check_cli_error "$name" "$pattern" "$work/out-$name" "$work" -- "$hcsl" -q reconstruct "$cap" -o "$work/out-$name"
}
broken() {  # broken NAME: a fresh copy of the good capture
  rm -rf "$work/$1"
  cp -r "$work/cap" "$work/$1"
  echo "$work/$1"
}

b=$(broken missing_frame); rm "$b/frames/white_0003.exr"
expect_error missing_frame "$b" "frames\[3\]\.file: file '.*white_0003\.exr' not found"
b=$(broken wrong_size); cp "$b/preview.png" "$b/frames/white_0002.png"
sed -i 's|frames/white_0002.exr|frames/white_0002.png|' "$b/capture.json"
expect_error wrong_size "$b" "white_0002\.png: frame is [0-9]+ x [0-9]+ px, capture.json expects 128 x 128"
b=$(broken unknown_key); sed -i 's/"voxel_size_mm"/"voxel_sise_mm"/' "$b/capture.json"
expect_error unknown_key "$b" "capture\.json:[0-9]+: geometry.*voxel_s.*(typo|did you mean)"
b=$(broken codes_mismatch)
/usr/bin/python3 - "$b/capture.json" <<'PY'
import json, sys
p = sys.argv[1]; c = json.load(open(p))
c["pattern_sets"][0]["codes"].append("0" * 32)
json.dump(c, open(p, "w"), indent=2)
PY
expect_error codes_mismatch "$b" "set 'white' has 25 codes but no frame for pattern 24"
add_mask() {  # add_mask CAPTURE_DIR: capture.json names dead.png as its dead-pixel mask
  /usr/bin/python3 - "$1/capture.json" <<'PY'
import json, sys
p = sys.argv[1]; c = json.load(open(p))
c["dead_pixel_mask"] = "dead.png"
json.dump(c, open(p, "w"), indent=2)
PY
}
b=$(broken mask_missing); add_mask "$b"
expect_error mask_missing "$b" "capture\.json: dead_pixel_mask: file '.*dead\.png' not found"
b=$(broken mask_wrong_size); add_mask "$b"; cp "$b/preview.png" "$b/dead.png"
expect_error mask_wrong_size "$b" "capture\.json.*dead_pixel_mask.*dead\.png' is [0-9]+ x [0-9]+ px, the frames are 128 x 128"
expect_error not_a_capture "$work/nothing-here" "nothing-here: capture directory not found"

[ $failures -eq 0 ] && echo "reconstruct CLI checks passed"
exit $failures
