#!/usr/bin/env bash
# Bad input through the CLI: each case must exit non-zero with one clear error line naming the
# problem, and leave no output directory (nor temporary siblings) behind.
# Usage: test_cli_errors.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$1
src=$2
work=$(mktemp -d)
source "$src/tests/cli/cli_checks.sh"
trap 'rm -rf "$work"' EXIT
failures=0

good="$src/scenes/thesis/bw-two-planes-32.json"

# expect_error NAME SCENE_FILE EXPECTED_REGEX [extra args]
expect_error() {
  local name=$1 scene=$2 pattern=$3
  shift 3
  local out="$work/out-$name"
  check_cli_error "$name" "$pattern" "$out" "$work" -- "$hcsl" -q simulate "$scene" -o "$out" "$@"
}

# A scene derived from the good one by a sed expression.
variant() {
  local name=$1 expr=$2
  sed -e "$expr" "$good" >"$work/$name.json"
  echo "$work/$name.json"
}

expect_error typo_key "$(variant typo 's/"thickness_mm": 1.0/"thikness_mm": 1.0/')" \
  'typo\.json:[0-9]+: volume\.materials\[0\]\.density\.shapes\[0\].*thickness_mm.*(typo|did you mean)'
expect_error unknown_key "$(variant unknown 's/"supersampling": 4,/"supersampling": 4, "colour": 1,/')" \
  'unknown\.json:[0-9]+: volume\.colour: unknown key'
expect_error wrong_type "$(variant wrongtype 's/"voxel_size_mm": 1.0/"voxel_size_mm": "1.0"/')" \
  'wrongtype\.json:[0-9]+: volume\.voxel_size_mm: expected a number, got a string'
expect_error bad_version "$(variant version 's/"version": 1/"version": 7/')" \
  'version\.json:[0-9]+: version: .*version 1, got 7'
expect_error bad_json "$(variant badjson 's/"version": 1,/"version": 1/')" \
  'badjson\.json:[0-9]+: invalid JSON'
expect_error missing_vdb \
  "$(variant missingvdb 's|"density": {|"density": { "vdb": "no-such-file.vdb" }, "unused": {|')" \
  'missingvdb\.json:[0-9]+: .*density\.vdb: .*no-such-file\.vdb: file not found'
expect_error too_large "$(variant large 's/"voxels": \[32, 32, 32\]/"voxels": [60000, 60000, 60000]/')" \
  'large\.json:[0-9]+: volume\.voxels: a 60000 x 60000 x 60000 volume with 24 patterns needs about .* of memory; this machine has .* available'
expect_error bad_glyph "$(variant glyph 's/"text": "C", "height_mm": 20, "rotation_deg": -90/"text": "C#", "height_mm": 20, "rotation_deg": -90/')" \
  'glyph\.json:[0-9]+: .*glyphs\[0\]\.text: the built-in font has no glyph'
expect_error bad_choice "$(variant choice 's/"normal_axis": "x", "position_mm": 10.5/"normal_axis": "w", "position_mm": 10.5/')" \
  "choice\.json:[0-9]+: .*normal_axis: expected one of 'x', 'y', 'z', got 'w'"
expect_error missing_scene "$work/nope.json" 'nope\.json.*(not exist|not found)'

# A grid name that does not exist in an existing .vdb: make one with the twin itself.
"$hcsl" -q simulate "$good" -o "$work/truth-source" --no-noise >/dev/null 2>&1 ||
  { echo "FAIL could not simulate the good scene"; failures=$((failures + 1)); }
cp "$work/truth-source/truth.vdb" "$work/truth.vdb"
rm -rf "$work/truth-source"
expect_error missing_grid \
  "$(variant missinggrid 's|"density": {|"density": { "vdb": "truth.vdb", "grid": "smoke" }, "unused": {|')" \
  "missinggrid\.json:[0-9]+: .*density\.grid: .*truth\.vdb: no float grid named 'smoke' \(the file has 'paper'"

# An existing non-empty output directory is not overwritten without --overwrite.
mkdir -p "$work/existing" && echo keep >"$work/existing/file"
stderr=$("$hcsl" -q simulate "$good" -o "$work/existing" 2>&1 >/dev/null)
if [ $? -eq 0 ] || [ "$(cat "$work/existing/file")" != keep ]; then
  echo "FAIL existing: output directory was touched"; failures=$((failures + 1))
else
  echo "ok   existing: $stderr"
fi

# Surfaces (issue 12): a missing mesh file, a glass index below 1, a tank around the camera.
milk="$src/scenes/bench/milk-in-tank-64.json"
surface_variant() {
  sed -e "$2" "$milk" >"$work/$1.json"
  echo "$work/$1.json"
}
expect_error surface_missing_mesh \
  "$(surface_variant nomesh 's/"name": "table", "shape": "plane", "size_mm": \[300, 300\],/"name": "table", "shape": "mesh", "file": "no-such-mesh.obj",/')" \
  'nomesh\.json:[0-9]+: surfaces\[1\]\.file: .*no-such-mesh\.obj: no such file'
expect_error surface_low_index "$(surface_variant lowindex 's/"glass": "N-BK7"/"index": 0.9/')" \
  'lowindex\.json:[0-9]+: surfaces\[0\]\.material\.index: .*>= 1'
expect_error surface_encloses_camera \
  "$(surface_variant hood 's/"size_mm": \[35, 35, 35\], "open_faces": \["-z"\],/"size_mm": [900, 900, 900],/')" \
  "hood\\.json:[0-9]+: surfaces\\[0\\]: the surface 'tank' encloses the camera"

# A typo'd (sub)command names the word and the choices, at every level.
check_cli_error typo_command "unknown command 'simulat' for 'hcsl' \(expected one of: simulate," "$work/x" "$work" -- \
  "$hcsl" simulat "$good" -o "$work/x"
check_cli_error typo_subcommand "unknown command 'swep' for 'hcsl optics' \(expected one of: sweep, report, bands\)" \
  "$work/x" "$work" -- "$hcsl" -q optics swep "$good" -o "$work/x"

[ $failures -eq 0 ] && echo "all CLI error cases passed" || echo "$failures CLI error case(s) failed"
exit $failures
