#!/usr/bin/env bash
# The demo: the thesis' black-and-white experiments end to end (thesis 4.1, Figs. 13-15) and Gu
# et al.'s EC/CV slabs: simulate with the twin, reconstruct (non-negative L1 with attenuation
# correction), evaluate against the ground truth, print the results table; and the unmixing
# case (scenes/spectral/eight-bands-four-dyes-32.json, dilute): four dye densities unmixed
# jointly from eight bands, with response_matrix.png and crosstalk.json.
# Usage: tools/demo.sh HCSL_BINARY OUT_DIR
set -euo pipefail
hcsl=$1
out=$2
"$hcsl" demo -o "$out" --scenes scenes
