#!/usr/bin/env bash
# The twin's single-pixel camera through the command line: hcsl simulate of a single-pixel scene
# writes an SPC capture that hcsl reconstruct reads; a folder of images (hcsl dataset vehicles)
# through it gives SPC captures that hcsl classify train/test classifies from the readings; bad
# scenes give one clear error line and leave nothing. Usage: test_cli_spc_twin.sh HCSL SOURCE_DIR
set -u
hcsl=$1
src=$2
work=$(mktemp -d)
source "$src/tests/cli/cli_checks.sh"
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }

out=$("$hcsl" -q simulate "$src/scenes/spc/vehicle-chip-diamond.json" -o "$work/chip") || fail "simulate: $out"
echo "$out" | grep -q "single-pixel camera, 64 x 64 pattern pixels, 1024 readings" || fail "summary: $out"
for f in capture.json truth.exr effective_photons.exr; do
  [ -s "$work/chip/$f" ] || fail "simulate did not write $f"
done
out=$("$hcsl" -q reconstruct "$work/chip" -o "$work/rec" --solver tv) || fail "reconstruct: $out"
[ -s "$work/rec/image.png" ] || fail "reconstruct did not write image.png"

# A PNG scene: a chip written by hcsl dataset vehicles.
"$hcsl" -q dataset vehicles --kind chips --size 32 --per-class 6 --seed 3 -o "$work/chips" >/dev/null ||
  fail "dataset vehicles"
png=$(ls "$work/chips/compact_sedan/"*.png | head -1)
cat > "$work/png.json" <<JSON
{"version": 1, "instrument": "single-pixel",
 "image": {"source": "png", "file": "$png"},
 "patterns": {"source": "walsh-hadamard", "fraction": 0.4, "complementary": true},
 "dmd": {"layout": "square"}, "detector": {"noise": "none"}}
JSON
out=$("$hcsl" -q simulate "$work/png.json" -o "$work/png") || fail "simulate png: $out"
echo "$out" | grep -q "32 x 32 pattern pixels, 820 readings" || fail "png summary: $out"
"$hcsl" -q reconstruct "$work/png" -o "$work/png-rec" --solver ls >/dev/null || fail "reconstruct png"

# Images through the twin, then classification from the readings.
out=$("$hcsl" -q simulate "$src/scenes/spc/vehicles-m0.1-snr20.json" --images "$work/chips" -o "$work/spc") ||
  fail "simulate --images: $out"
echo "$out" | grep -q "18 images of 3 classes" || fail "images summary: $out"
[ -s "$work/spc/dataset.json" ] || fail "no dataset.json"
[ -s "$work/spc/compact_sedan/compact_sedan_0000/capture.json" ] || fail "no capture per image"
out=$("$hcsl" -q classify train "$work/spc" --hidden 5 --epochs 50 -o "$work/model") || fail "classify train: $out"
echo "$out" | grep -q "18 SPC captures (their readings), N = 1024 pixels, M = 102" || fail "train summary: $out"
grep -q '"input": "spc-readings"' "$work/model/model.json" || fail "model input not recorded"
"$hcsl" -q classify test "$work/model" "$work/spc" >/dev/null || fail "classify test"

# Bad input: one line, nothing written.
printf '{"version": 1, "instrument": "single-pixel", "image": {"source": "vehicle-chip", "class": "compact_sedan"},\n "patterns": {"source": "walsh-hadamard", "measurements": 8, "sed": 2}}\n' > "$work/typo.json"
check_cli_error "scene typo" "patterns.sed" "$work/typo-out" "$work" -- "$hcsl" simulate "$work/typo.json" -o "$work/typo-out"
printf '{"version": 1, "instrument": "single-pixel", "image": {"source": "vehicle-chip", "class": "compact_sedan"},\n "patterns": {"source": "walsh-hadamard", "measurements": 5000}}\n' > "$work/big.json"
check_cli_error "M > N" "patterns.measurements: expected 1 .. 4096" "$work/big-out" "$work" -- "$hcsl" simulate "$work/big.json" -o "$work/big-out"
printf '{"version": 1, "instrument": "single-pixel-camera"}\n' > "$work/inst.json"
check_cli_error "instrument" "instrument: expected one of" "$work/inst-out" "$work" -- "$hcsl" simulate "$work/inst.json" -o "$work/inst-out"
check_cli_error "no attenuation on spc" "--no-attenuation.*single-pixel" "$work/na-out" "$work" -- "$hcsl" simulate "$src/scenes/spc/vehicles-m0.1-snr20.json" --no-attenuation -o "$work/na-out"
check_cli_error "no fidelity on spc" "--fidelity.*single-pixel" "$work/fa-out" "$work" -- "$hcsl" simulate "$src/scenes/spc/vehicles-m0.1-snr20.json" --fidelity auto -o "$work/fa-out"
check_cli_error "images needs spc" "--images" "$work/img-out" "$work" -- "$hcsl" simulate "$src/scenes/thesis/bw-two-planes-32.json" --images "$work/chips" -o "$work/img-out"
check_cli_error "M with spc" "drop --measurements" "$work/m-out" "$work" -- "$hcsl" classify train "$work/spc" -m 10 -o "$work/m-out"
check_cli_error "image model on spc" "trained on SPC readings|expected a folder of SPC" "$work/t-out" "$work" -- "$hcsl" classify test "$work/model" "$work/chips" -o "$work/t-out"

[ $failures -eq 0 ] && echo PASS || { echo "$failures failure(s)"; exit 1; }
