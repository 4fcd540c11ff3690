#!/usr/bin/env bash
# Usage errors of every hcsl subcommand: each bad value of each numeric (and choice) option, an
# unknown option, a missing required option must exit with status 2 and print exactly one line
# "hcsl: error: --OPT: expected RANGE, got VALUE" (the value as typed), nothing on stdout, and
# write nothing. --help exits 0; a runtime error (a missing input file) exits 1.
# Usage: test_cli_usage.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$(realpath "$1")
src=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
failures=0
checks=0
scene="$src/scenes/thesis/bw-two-planes-32.json"
out="$work/out"

# expect_usage OPTION VALUE -- COMMAND...: exit 2, one stderr line naming OPTION and VALUE.
expect_usage() {
  local option=$1 value=$2
  shift 3
  local stdout stderr rc problems=""
  stdout=$("$@" 2>"$work/stderr")
  rc=$?
  stderr=$(cat "$work/stderr")
  checks=$((checks + 1))
  [ $rc -eq 2 ] || problems+=" exit status $rc, not 2;"
  [ "$(printf '%s\n' "$stderr" | grep -c .)" -eq 1 ] || problems+=" not exactly one line;"
  [ -z "$stdout" ] || problems+=" wrote to stdout;"
  case "$stderr" in
    "hcsl: error: $option: "*) ;;
    *) problems+=" not 'hcsl: error: $option: ...';" ;;
  esac
  if [ -n "$value" ]; then
    case "$stderr" in
      *"got $value"*) ;;
      *) problems+=" does not echo the value '$value';" ;;
    esac
  fi
  [ ${#stderr} -le 240 ] || problems+=" longer than 240 characters;"
  # No huge numbers (CLI11's ranges printed 1.79769e+308 in full): only digits the user typed.
  if printf '%s' "$stderr" | sed "s/got $value//" | grep -Eq '[0-9]{21,}'; then
    problems+=" prints a huge number;"
  fi
  [ ! -e "$out" ] || problems+=" output written;"
  if [ -n "$problems" ]; then
    echo "FAIL $* ->$problems"
    echo "  stderr: $stderr"
    failures=$((failures + 1))
  fi
}

# bad_values "BASE ARGS" OPTION VALUE...: each value in turn after the base command line.
bad_values() {
  local base=$1 option=$2
  shift 2
  local v
  for v in "$@"; do
    # shellcheck disable=SC2086
    expect_usage "$option" "$v" -- "$hcsl" -q $base "$option" "$v"
  done
}

ints_ge1=(0 -1 abc 1.5 '' 1e3 0x10 99999999999999999999999)
seeds=(-1 abc 1.5 '' 99999999999999999999999)
finite=(nan inf -inf abc 1e999 '')

# --- global options, before and after the subcommand ---
bad_values "" --threads "${ints_ge1[@]}"
for v in 0 -2 abc; do
  expect_usage --threads "$v" -- "$hcsl" -q simulate "$scene" -o "$out" --threads "$v"
done

# --- simulate ---
sim="simulate $scene -o $out"
bad_values "$sim" --seed "${seeds[@]}"

# --- reconstruct (the capture need not exist: options are checked first) ---
rec="reconstruct $work/capture -o $out"
bad_values "$rec" --solver l2 L1 ''
bad_values "$rec" --epsilon -1 nan inf abc ''
bad_values "$rec" --attenuation-correction maybe ''
bad_values "$rec" --extinction-ratio nan 0.5 0 -1 inf abc
bad_values "$rec" --tolerance nan 0 -1e-3 inf abc
bad_values "$rec" --tv-weight nan -1 inf abc

# --- evaluate ---
bad_values "evaluate $work/v.vdb --truth $work/t.vdb" --threshold nan -1 inf abc

# --- optics sweep ---
bad_values "optics sweep $work/sweep.json -o $out" --top 0 -3 abc 1.5

# --- classify train / test / sweep ---
train="classify train $work/data -m 8 -o $out"
bad_values "$train" --kind dense ''
bad_values "$train" --trainer sgd
bad_values "$train" --seed "${seeds[@]}"
bad_values "$train" --epochs "${ints_ge1[@]}"
bad_values "$train" --max-fail 0 -1 abc
bad_values "$train" --min-grad "${finite[@]}" -1
bad_values "$train" --batch-size "${ints_ge1[@]}"
bad_values "$train" --learning-rate "${finite[@]}" 0 -0.1
bad_values "$train" --hidden "${ints_ge1[@]}"
bad_values "classify train $work/data -o $out" --measurements 0 -3 abc 1.5 ''
bad_values "classify train $work/data -o $out" --fraction 0 1.5 -0.1 nan inf abc ''
for v in 0 1.5 abc; do  # -m and -f are reported by their long names
  expect_usage --fraction "$v" -- "$hcsl" -q classify train "$work/data" -o "$out" -f "$v"
  expect_usage --measurements "$v" -- "$hcsl" -q classify train "$work/data" -o "$out" -m "$v"
done
test_cmd="classify test $work/model $work/data"
bad_values "$test_cmd" --snr-db "${finite[@]}"
bad_values "$test_cmd" --noise-seed "${seeds[@]}"
bad_values "$test_cmd" --split everything
bad_values "$test_cmd" --noise-domain sensor
sweep="classify sweep $work/data -o $out"
bad_values "$sweep" --fractions 0 nan abc
bad_values "$sweep" --hidden 0 abc
bad_values "$sweep" --snr-db nan abc
# In a list the message names the bad element.
expect_usage --fractions 1.5 -- "$hcsl" -q $sweep --fractions 0.1,1.5
expect_usage --hidden -1 -- "$hcsl" -q $sweep --hidden 10,-1
expect_usage --snr-db inf -- "$hcsl" -q $sweep --snr-db 10,inf
bad_values "$sweep" --repeats "${ints_ge1[@]}"
bad_values "$sweep" --epochs -1
bad_values "$sweep" --batch-size 0
bad_values "$sweep" --noise-domain sensor

# --- dataset vehicles ---
veh="dataset vehicles -o $out"
bad_values "$veh" --kind trucks
bad_values "$veh" --per-class 0 -1 abc 1000001
bad_values "$veh" --size 0 48 8192 -64 abc
bad_values "$veh" --pixel-m 0 -1 nan inf
bad_values "$veh" --seed "${seeds[@]}"
bad_values "$veh" --supersampling 0 17 abc
bad_values "$veh" --elevation nan 5 95
bad_values "$veh" --elevation-jitter -1 nan 81
bad_values "$veh" --scale-jitter -0.1 0.5 nan
bad_values "$veh" --dims-jitter 0.3 nan
bad_values "$veh" --temp-jitter-k -1 nan
bad_values "$veh" --engine-jitter-k -1 inf
bad_values "$veh" --ambient-jitter-k -1 nan
bad_values "$veh" --ground-k 0 nan
bad_values "$veh" --ground-amplitude-k -1 nan
bad_values "$veh" --sky-k -1 nan
bad_values "$veh" --netd-mk -1 nan
bad_values "$veh" --snr-db nan inf
bad_values "$veh" --fpn-mk -1 nan
bad_values "$veh" --translate -1 nan
bad_values "$veh" --occlusion 0.95 -0.1 nan
bad_values "$veh" --vehicles 0 9
bad_values "$veh" --frames-per-lap 7 0
bad_values "$veh" --counts 1,2 a,b,c 1,2,-3
for v in nan 0 -1; do
  expect_usage --band "$v" -- "$hcsl" -q dataset vehicles -o "$out" --band "$v" 14
done
expect_usage --band "" -- "$hcsl" -q dataset vehicles -o "$out" --band 14 8  # LO >= HI
expect_usage --band "" -- "$hcsl" -q dataset vehicles -o "$out" --band 8
expect_usage --translate "" -- "$hcsl" -q dataset vehicles -o "$out" --translate 3  # chips

# --- tradeoff ---
tr="tradeoff $scene -o $out"
bad_values "$tr" --mc-samples 0 -1 abc
bad_values "$tr" --repeats 0 abc
bad_values "$tr" --reconstruction lp

# --- unknown options, missing required options, option combinations: every subcommand ---
for cmd in "simulate $scene -o $out" "reconstruct $work/c -o $out" "evaluate $work/v --truth $work/t" \
  "demo -o $out" "patterns $work/p.json -o $out" "optics sweep $work/s.json -o $out" \
  "optics report $work/p.json" "classify train $work/d -m 8 -o $out" "classify test $work/m $work/d" \
  "classify sweep $work/d -o $out" "dataset vehicles -o $out" "tradeoff $scene -o $out"; do
  # shellcheck disable=SC2086
  expect_usage --frobnicate "" -- "$hcsl" -q $cmd --frobnicate
done
expect_usage --no-such "" -- "$hcsl" --no-such
expect_usage --output "" -- "$hcsl" -q simulate "$scene"
expect_usage --output "" -- "$hcsl" -q reconstruct "$work/c"
expect_usage --output "" -- "$hcsl" -q patterns "$work/p.json"
expect_usage --truth "" -- "$hcsl" -q evaluate "$work/v"
expect_usage --measurements "" -- "$hcsl" -q classify train "$work/d" -o "$out"
expect_usage --measurements "" -- "$hcsl" -q classify train "$work/d" -m 4 -f 0.1 -o "$out"
expect_usage --counts "" -- "$hcsl" -q dataset vehicles -o "$out" --counts 1,1,1 --per-class 2

# A mistyped or missing (sub)command: status 2, one line.
for args in "simulat" "optics swep" "classify" "dataset lorries"; do
  # shellcheck disable=SC2086
  "$hcsl" $args >/dev/null 2>"$work/stderr"
  rc=$?
  checks=$((checks + 1))
  if [ $rc -ne 2 ] || [ "$(grep -c . "$work/stderr")" -ne 1 ] || ! grep -q '^hcsl: error: ' "$work/stderr"; then
    echo "FAIL hcsl $args: status $rc, stderr: $(cat "$work/stderr")"
    failures=$((failures + 1))
  fi
done

# --help of every command exits 0 and states the ranges; the main help documents the statuses.
for args in "" "simulate" "reconstruct" "evaluate" "demo" "patterns" "optics sweep" "optics report" \
  "classify train" "classify test" "classify sweep" "dataset vehicles"; do
  # shellcheck disable=SC2086
  "$hcsl" $args --help >"$work/help" 2>&1
  rc=$?
  checks=$((checks + 1))
  [ $rc -eq 0 ] || { echo "FAIL hcsl $args --help: status $rc"; failures=$((failures + 1)); }
done
checks=$((checks + 3))
"$hcsl" --help | grep -q "Exit status: 0 success; 1 runtime error" ||
  { echo "FAIL hcsl --help does not document the exit statuses"; failures=$((failures + 1)); }
"$hcsl" classify train --help | grep -q -- "--epochs INT=1000 .*\[an integer >= 1\]" ||
  { echo "FAIL classify train --help does not state the --epochs range"; failures=$((failures + 1)); }
"$hcsl" reconstruct --help | grep -q -- "--extinction-ratio .*\[a finite number >= 1\]" ||
  { echo "FAIL reconstruct --help does not state the --extinction-ratio range"; failures=$((failures + 1)); }

# A runtime error (a missing input) is status 1, not 2.
"$hcsl" -q simulate "$work/no-such-scene.json" -o "$out" >/dev/null 2>&1
rc=$?
checks=$((checks + 1))
[ $rc -eq 1 ] || { echo "FAIL missing scene: status $rc, not 1"; failures=$((failures + 1)); }

# Accepted spellings of valid values still work (normalised before CLI11 converts them: "010"
# is ten, not octal eight): the seed is recorded in capture.json.
if "$hcsl" -q simulate "$scene" -o "$work/seeded" --seed 010 --no-noise >/dev/null 2>"$work/stderr" &&
   grep -q '"seed": 10' "$work/seeded/capture.json"; then
  :
else
  echo "FAIL --seed 010: $(cat "$work/stderr")"; failures=$((failures + 1))
fi
checks=$((checks + 1))

if [ $failures -eq 0 ]; then
  echo "all $checks usage checks passed"
else
  echo "$failures of $checks usage checks failed"
fi
exit $((failures > 0))
