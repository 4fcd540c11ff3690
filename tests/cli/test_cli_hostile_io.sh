#!/usr/bin/env bash
# hcsl against hostile input and faults (issue 9, defects 1, 2, 4, 6, 8), end to end:
#   - a scene of 100 000 nested arrays is refused in one line, fast;
#   - truncated / corrupt .vdb files (scene density, evaluate --truth, a capture's ground truth)
#     fail within seconds with one line naming the file;
#   - outputs never replace a device node, a symlink, an input of the same run or a foreign
#     directory; `-o ''` is an error; write errors name the -o path, not the staging path;
#   - SIGINT / SIGTERM during `simulate` leave no staging directory; after kill -9 the next run
#     into the same parent removes the dead process's leftover.
# Usage: test_cli_hostile_io.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }
ok() { echo "ok   $*"; }
source "$src/tests/cli/cli_checks.sh"
scene32="$src/scenes/thesis/bw-two-planes-32.json"
scene128="$src/scenes/thesis/bw-two-planes-128.json"

# A reference capture (its truth.vdb is the valid .vdb cut below).
"$hcsl" -q simulate "$scene32" -o "$work/cap" >/dev/null || fail "reference simulate"
[ -f "$work/cap/.hcsl-output" ] || fail "capture directory has no .hcsl-output marker"

# -- defect 1: deep nesting --------------------------------------------------------------------
head -c 100000 /dev/zero | tr '\0' '[' >"$work/deep.json"
head -c 100000 /dev/zero | tr '\0' ']' >>"$work/deep.json"
mkdir -p "$work/d1"
start=$(date +%s%N)
check_cli_error "100 000 nested arrays" "^hcsl: error: $work/deep.json:1: nesting deeper than 256 levels$" \
  "$work/d1/out" "$work/d1" -- timeout 20 "$hcsl" -q simulate "$work/deep.json" -o "$work/d1/out"
ms=$((($(date +%s%N) - start) / 1000000))
[ $ms -lt 5000 ] || fail "deep nesting took $ms ms"

# -- defect 2: truncated and corrupt .vdb ------------------------------------------------------
vdb_size=$(stat -c %s "$work/cap/truth.vdb")
mkdir -p "$work/d2"
cat >"$work/d2/scene.json" <<JSON
{
  "version": 1, "name": "vdb-scene",
  "volume": { "voxels": [32, 32, 32], "voxel_size_mm": 1.0,
    "materials": [ { "name": "paper", "scattering_per_mm": 0.06, "absorption_per_mm": 0.01,
                     "density": { "vdb": "cut.vdb" } } ] },
  "projector": { "stripes": 32, "stripe_irradiance_photons_per_s_mm2": 1e13,
    "pattern_sets": [ { "name": "white", "patterns": 4, "probability": 0.5, "exposure_s": 0.01 } ] },
  "camera": { "binning": 4, "noise": false },
  "simulation": { "integrator": "aligned", "attenuation": true, "seed": 1 }
}
JSON
cp "$work/cap/truth.vdb" "$work/d2/cut.vdb"
"$hcsl" -q simulate "$work/d2/scene.json" -o "$work/d2/ok" >/dev/null || fail "scene with a valid .vdb"
rm -rf "$work/d2/ok"
cp -r "$work/cap" "$work/d2/capcut"
for k in 1 16 31; do
  n=$((vdb_size * k / 32))
  head -c $n "$work/cap/truth.vdb" >"$work/d2/cut.vdb"
  check_cli_error "scene density .vdb cut to $k/32" \
    "^hcsl: error: $work/d2/scene.json:[0-9]+: volume\.materials\[0\]\.density\.vdb: $work/d2/cut.vdb: .{1,400}$" \
    "$work/d2/out" "$work/d2" -- timeout 10 "$hcsl" -q simulate "$work/d2/scene.json" -o "$work/d2/out"
  check_cli_error "evaluate --truth cut to $k/32" "^hcsl: error: $work/d2/cut.vdb: .{1,400}$" \
    "$work/d2/m.json" "$work/d2" -- timeout 10 "$hcsl" -q evaluate "$work/cap/truth.vdb" --grid paper \
    --truth "$work/d2/cut.vdb" --json "$work/d2/m.json"
  cp "$work/d2/cut.vdb" "$work/d2/capcut/truth.vdb"
  check_cli_error "capture ground truth cut to $k/32" "^hcsl: error: $work/d2/capcut/truth.vdb: .{1,400}$" \
    "$work/d2/rec" "$work/d2" -- timeout 20 "$hcsl" -q reconstruct "$work/d2/capcut" -o "$work/d2/rec"
done

# -- defect 4: outputs never replace special files, links, inputs or foreign directories --------
mkdir -p "$work/d4"
if [ -c /dev/null ]; then
  check_cli_error "--json onto /dev/null" "^hcsl: error: /dev/null: is not a regular file" \
    "$work/d4/none" "/dev" -- "$hcsl" -q evaluate "$work/cap/truth.vdb" --grid paper \
    --truth "$work/cap/truth.vdb" --json /dev/null
  [ -c /dev/null ] || fail "/dev/null is no longer a character device"
fi
echo "target" >"$work/d4/target.txt"
ln -s target.txt "$work/d4/link.json"
check_cli_error "--json onto a symlink" "^hcsl: error: $work/d4/link.json: is a symbolic link" \
  "$work/d4/none" "$work/d4" -- "$hcsl" -q evaluate "$work/cap/truth.vdb" --grid paper \
  --truth "$work/cap/truth.vdb" --json "$work/d4/link.json"
[ -L "$work/d4/link.json" ] && [ "$(cat "$work/d4/target.txt")" = target ] || fail "symlink or its target changed"
cp "$work/cap/truth.vdb" "$work/d4/t.vdb"
check_cli_error "--json onto the --truth input" "^hcsl: error: $work/d4/t.vdb: is an input of this run" \
  "$work/d4/none" "$work/d4" -- "$hcsl" -q evaluate "$work/cap/truth.vdb" --grid paper \
  --truth "$work/d4/t.vdb" --json "$work/d4/t.vdb"
cmp -s "$work/cap/truth.vdb" "$work/d4/t.vdb" || fail "the --truth input was changed"
cp "$scene32" "$work/d4/S.json"
check_cli_error "simulate S.json -o S.json --overwrite" "^hcsl: error: $work/d4/S.json: is an input of this run" \
  "$work/d4/none" "$work/d4" -- "$hcsl" -q simulate "$work/d4/S.json" -o "$work/d4/S.json" --overwrite
cmp -s "$scene32" "$work/d4/S.json" || fail "the input scene was changed"
check_cli_error "reconstruct CAP -o CAP --overwrite" "^hcsl: error: $work/cap: holds an input of this run" \
  "$work/d4/none" "$work/d4" -- "$hcsl" -q reconstruct "$work/cap" -o "$work/cap" --overwrite
[ -f "$work/cap/capture.json" ] || fail "the capture was replaced"
mkdir -p "$work/d4/foreign" && echo "mine" >"$work/d4/foreign/notes.txt"
check_cli_error "--overwrite of a foreign directory" "^hcsl: error: $work/d4/foreign: is not a directory hcsl wrote" \
  "$work/d4/none" "$work/d4" -- "$hcsl" -q simulate "$scene32" -o "$work/d4/foreign" --overwrite
[ "$(cat "$work/d4/foreign/notes.txt")" = mine ] || fail "the foreign directory was changed"
ln -s "$work/cap" "$work/d4/caplink"
check_cli_error "-o onto a symlinked directory" "^hcsl: error: $work/d4/caplink: is a symbolic link" \
  "$work/d4/none" "$work/d4" -- "$hcsl" -q simulate "$scene32" -o "$work/d4/caplink" --overwrite
"$hcsl" -q simulate "$scene32" -o "$work/d4/mine" --no-noise >/dev/null || fail "simulate d4/mine"
"$hcsl" -q simulate "$scene32" -o "$work/d4/mine" --no-noise --overwrite >/dev/null ||
  fail "--overwrite of a directory hcsl wrote"

# -- defect 6: -o '' and write errors naming the user's path ------------------------------------
mkdir -p "$work/d6"
check_cli_error "-o ''" "^hcsl: error: '': the output path is empty" "$work/d6/none" "$work/d6" -- \
  "$hcsl" -q simulate "$scene32" -o ''
# A file-size limit makes every write past 8 KiB fail (EFBIG), as a full disk would.
msg=$(cd "$work/d6" && (ulimit -f 8; trap '' XFSZ; "$hcsl" -q simulate "$scene32" -o "$work/d6/out" 2>&1 >/dev/null))
rc=$?
if [ $rc -ne 0 ] && printf '%s' "$msg" | grep -q "^hcsl: error: $work/d6/out/" &&
  ! printf '%s' "$msg" | grep -q '\.tmp-' && [ ! -e "$work/d6/out" ] && ! ls -a "$work/d6" | grep -q '\.tmp-'; then
  ok "a write error names the -o path: $msg"
else
  fail "write error: rc $rc, message: $msg"
fi

# -- defect 8: signals -------------------------------------------------------------------------
# Starts simulate of the 128^3 scene into $1/out in the background, waits until its staging
# directory exists, then sends signal $2. Prints the exit status.
run_and_signal() {
  local parent=$1 sig=$2 pid i
  set -m  # a background job of its own: SIGINT is not ignored
  "$hcsl" -q simulate "$scene128" -o "$parent/out" >/dev/null 2>&1 &
  pid=$!
  set +m
  for i in $(seq 1 1200); do
    ls -a "$parent" 2>/dev/null | grep -q '^\.out\.tmp-' && break
    sleep 0.05
  done
  kill -s "$sig" $pid 2>/dev/null
  wait $pid
  echo $?
}
for sig in INT TERM; do
  mkdir -p "$work/d8-$sig"
  rc=$(run_and_signal "$work/d8-$sig" $sig)
  left=$(ls -a "$work/d8-$sig" | grep -c '\.tmp-')
  expected=$((128 + $(kill -l $sig)))
  # The signal may land after the atomic rename (the run had finished writing): then OUT is the
  # complete capture, never a partial one.
  if [ ! -e "$work/d8-$sig/out" ] || [ -f "$work/d8-$sig/out/capture.json" ]; then
    whole=1
  else
    whole=0
  fi
  if [ "$rc" -eq $expected ] && [ "$left" -eq 0 ] && [ "$whole" -eq 1 ]; then
    ok "SIG$sig during simulate: exit $rc, no staging left"
  else
    fail "SIG$sig during simulate: exit $rc (expected $expected), $left staging entries left, out complete or absent: $whole"
  fi
done
mkdir -p "$work/d8-KILL"
rc=$(run_and_signal "$work/d8-KILL" KILL)
left=$(ls -a "$work/d8-KILL" | grep -c '\.tmp-')
[ "$rc" -eq 137 ] && [ "$left" -eq 1 ] || fail "kill -9: exit $rc, $left staging entries (expected 137, 1)"
"$hcsl" -q simulate "$scene32" -o "$work/d8-KILL/next" --no-noise >/dev/null || fail "run after kill -9"
left=$(ls -a "$work/d8-KILL" | grep -c '\.tmp-')
if [ "$left" -eq 0 ] && [ -f "$work/d8-KILL/next/capture.json" ]; then
  ok "kill -9: the next run into the same parent removed the dead process's staging"
else
  fail "kill -9: $left staging entries left after the next run"
fi

[ $failures -eq 0 ] && echo "hostile I/O CLI checks passed"
exit $failures
