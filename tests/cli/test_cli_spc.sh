#!/usr/bin/env bash
# hcsl import spc / reconstruct of a single-pixel capture end to end (the Rice Mug32 data when
# ../shared/data/spc has it; skipped otherwise), and bad .mat input: one clear error line naming
# the file and the variable, nothing written. Usage: test_cli_spc.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$1
src=$2
work=$(mktemp -d)
source "$src/tests/cli/cli_checks.sh"
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }

mug=${HCSL_MUG32:-$src/../shared/data/spc/Mug32_singlepixcam.mat}
if [ ! -f "$mug" ]; then
  echo "skipped: Mug32_singlepixcam.mat is absent"
  exit 0
fi

"$hcsl" -q import spc "$mug" --A A --y y --shape 32x32 --order column-major -o "$work/mug" >/dev/null ||
  fail "import spc"
out=$("$hcsl" -q reconstruct "$work/mug" -o "$work/rec" --solver tv) || fail "reconstruct: $out"
for f in image.png image.exr spc_reconstruction.json figure.png; do
  [ -s "$work/rec/$f" ] || fail "reconstruct did not write $f"
done
echo "$out" | grep -q "tv (pdhg-tv)" || fail "no TV line: $out"
grep -q '"l1_basis": "haar"' "$work/rec/spc_reconstruction.json" || fail "report lacks l1_basis haar"
out=$("$hcsl" -q reconstruct "$work/mug" -o "$work/rec97" --solver l1 --basis cdf97) ||
  fail "reconstruct --basis cdf97: $out"
echo "$out" | grep -q "l1 (pdhg-l1-cdf97)" || fail "no CDF 9/7 L1 line: $out"
grep -q '"l1_basis": "cdf97"' "$work/rec97/spc_reconstruction.json" || fail "report lacks l1_basis cdf97"
ANY_LINES=1 check_cli_error bad_basis "--basis: .*haar.*cdf97.*dct" "$work/rec-bad" "$work" -- \
  "$hcsl" -q reconstruct "$work/mug" -o "$work/rec-bad" --basis wavelet

# expect_error NAME REGEX ARGS...: hcsl import spc ARGS -o OUT fails cleanly
expect_error() {
  local name=$1 pattern=$2
  shift 2
  check_cli_error "$name" "$pattern" "$work/out-$name" "$work" -- "$hcsl" -q import spc "$@" -o "$work/out-$name"
}
expect_error missing_variable "Mug32_singlepixcam\.mat: no variable 'Phi' .*\(it holds: y, A\)" \
  "$mug" --A Phi --y y --shape 32x32
expect_error shape_vs_n "Mug32_singlepixcam\.mat: variable 'A': 410 x 1024 patterns, but --shape 16x16 has N = 256" \
  "$mug" --A A --y y --shape 16x16
expect_error readings_not_vector "Mug32_singlepixcam\.mat: variable 'A': a 410 x 1024 matrix, expected a vector" \
  "$mug" --A A --y A --shape 32x32
printf 'not a mat file at all' >"$work/bad.mat"
expect_error not_mat "bad\.mat: not a MATLAB \.mat file that libmatio can read" "$work/bad.mat" --shape 32x32
expect_error bad_shape "--shape: expected WIDTHxHEIGHT" "$mug" --shape 32by32

[ $failures -eq 0 ] || { echo "$failures failure(s)"; exit 1; }
echo "all spc CLI checks passed"
