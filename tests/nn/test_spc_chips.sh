#!/usr/bin/env bash
# Vehicles through the twin's single-pixel camera against today's image-domain measurement path,
# on the same chips (hcsl dataset vehicles --seed 1: 364 x 64 x 64), M/N = 0.1 (M = 410 0/1
# double-permuted Walsh-Hadamard rows, no DC row), 10 hidden, SCG, trained clean, tested at
# 20 dB SNR of each sample's detector readings, seeds 1..R (patterns, split and weights change with
# the seed; R = ${REPEATS:-10}):
#   image path: classify train CHIPS --kind binary -f 0.1 --seed s, classify test --split test
#               --snr-db 20 --noise-domain detector (and --noise-domain image, reported only)
#   SPC path:   hcsl simulate on every chip through a diamond-DMD single-pixel scene with pattern
#               seed s, once with an ideal detector (train) and once with 20 dB SNR detector noise
#               (test; detector seed s), classify train/test on the captures' readings.
# Fails when the network's mean test accuracy of the two paths differs by more than 1 point.
# Usage: test_spc_chips.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$1
src=$2
repeats=${REPEATS:-10}
# FORM=complementary: every pattern and its complement (2 M readings, differenced) against the
# image path's --kind complementary.
form=${FORM:-zero-one}
if [ "$form" = complementary ]; then kind=complementary; comp=true; else kind=binary; comp=false; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$hcsl" -q dataset vehicles --kind chips --seed 1 -o "$work/chips" >/dev/null || { echo "FAIL: dataset"; exit 1; }
for s in $(seq 1 "$repeats"); do
  for noise in clean snr20; do
    if [ $noise = clean ]; then det='{"noise": "none"}'; else det="{\"noise\": \"snr\", \"snr_db\": 20, \"seed\": $s}"; fi
    cat > "$work/$noise-$s.json" <<JSON
{"version": 1, "instrument": "single-pixel",
 "patterns": {"source": "walsh-hadamard", "seed": $s, "fraction": 0.1, "exclude_dc": true, "complementary": $comp},
 "dmd": {"layout": "diamond", "lines_per_pixel": 4}, "detector": $det}
JSON
    "$hcsl" -q simulate "$work/$noise-$s.json" --images "$work/chips" -o "$work/spc-$noise-$s" >/dev/null ||
      { echo "FAIL: simulate $noise $s"; exit 1; }
  done
  "$hcsl" -q classify train "$work/spc-clean-$s" --hidden 10 --seed "$s" -o "$work/m-spc-$s" >/dev/null ||
    { echo "FAIL: train spc $s"; exit 1; }
  "$hcsl" -q classify test "$work/m-spc-$s" "$work/spc-snr20-$s" --split test -o "$work/t-spc-$s" >/dev/null ||
    { echo "FAIL: test spc $s"; exit 1; }
  "$hcsl" -q classify train "$work/chips" --kind $kind -f 0.1 --hidden 10 --seed "$s" -o "$work/m-img-$s" >/dev/null ||
    { echo "FAIL: train image $s"; exit 1; }
  for domain in detector image; do
    "$hcsl" -q classify test "$work/m-img-$s" "$work/chips" --split test --snr-db 20 \
      --noise-domain $domain --noise-seed "$s" -o "$work/t-img-$domain-$s" >/dev/null ||
      { echo "FAIL: test image $s"; exit 1; }
  done
done
/usr/bin/python3 - "$work" "$repeats" <<'PY'
import json, sys
work, n = sys.argv[1], int(sys.argv[2])
def mean(pattern, method):
    a = [json.load(open(f"{work}/{pattern.format(s)}/results.json"))[method]["accuracy"] for s in range(1, n + 1)]
    return 100 * sum(a) / len(a)
def clean(pattern):
    a = [json.load(open(f"{work}/{pattern.format(s)}/model.json"))["metrics"]["network"]["test_accuracy"] for s in range(1, n + 1)]
    return 100 * sum(a) / len(a)
img, spc = mean("t-img-detector-{}", "network"), mean("t-spc-{}", "network")
print(f"clean test accuracy: image path {clean('m-img-{}'):.2f} %, SPC path {clean('m-spc-{}'):.2f} %")
print(f"20 dB detector noise, network: image path {img:.2f} %, SPC path {spc:.2f} % (difference {spc - img:+.2f} points)")
print(f"20 dB detector noise, smashed filter: image path {mean('t-img-detector-{}', 'smashed_filter'):.2f} %, "
      f"SPC path {mean('t-spc-{}', 'smashed_filter'):.2f} %")
print(f"20 dB image-domain noise (reported only), network {mean('t-img-image-{}', 'network'):.2f} %, "
      f"smashed filter {mean('t-img-image-{}', 'smashed_filter'):.2f} %")
if abs(spc - img) > 1.0:
    print(f"FAIL: the SPC path's network accuracy differs from the image path's by {spc - img:+.2f} points (> 1)")
    sys.exit(1)
print("PASS")
PY
