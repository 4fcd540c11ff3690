#!/usr/bin/env bash
# The project's own reconstruction regression suite: runs scenes/studies/regression.json and
# checks every figure of merit against scenes/studies/regression-baseline.json (made by
# `hcsl study baseline` from the code of the commit that shipped it). A change that worsens a
# reconstruction beyond the baseline's tolerances fails here, listing point and seed; JUnit XML
# goes to $HCSL_JUNIT_DIR/study-regression.xml when that is set (for a CI system).
# Usage: test_study_regression.sh HCSL_BINARY SOURCE_DIR [SUITE]   (SUITE: regression (default)
# or regression-large: scenes/studies/SUITE.json against SUITE-baseline.json)
set -u
hcsl=$(realpath "$1")
src=$(realpath "$2")
suite=${3:-regression}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
junit="${HCSL_JUNIT_DIR:-$work}/study-$suite.xml"
start=$(date +%s)
"$hcsl" -q study "$src/scenes/studies/$suite.json" -o "$work/out" --no-plots >"$work/run.txt" || {
  cat "$work/run.txt"
  echo "FAIL the regression study did not run"
  exit 1
}
tail -1 "$work/run.txt"
"$hcsl" -q study check "$work/out" --baseline "$src/scenes/studies/$suite-baseline.json" --junit "$junit"
rc=$?
echo "$suite suite: $(($(date +%s) - start)) s, JUnit XML: $junit"
exit $rc
