#!/usr/bin/env bash
# The demo: simulate the thesis' black-and-white experiments (Figs. 13-15) and Gu et al.'s
# EC/CV slabs with the digital twin. Usage: tools/demo.sh HCSL_BINARY OUT_DIR
set -euo pipefail
hcsl=$1
out=$2
mkdir -p "$out"
for scene in scenes/thesis/bw-two-planes-32.json scenes/thesis/bw-two-planes-128.json \
  scenes/gu2008/ec-cv-slabs.json; do
  name=$(basename "$scene" .json)
  "$hcsl" simulate "$scene" -o "$out/$name" --overwrite
done
echo
echo "Captures written to $out/: each has capture.json, frames/*.exr, truth.vdb,"
echo "preview.png (first frames) and truth_projection.png (the ground truth as the camera sees it)."
