#!/usr/bin/env bash
# hcsl classify through the CLI: bad input must exit non-zero with one clear error line naming
# the problem and leave no output (nor temporary siblings) behind; a good run writes a model that
# `classify test` loads again. Usage: test_classify_cli.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$1
src=$2
work=$(mktemp -d)
source "$src/tests/cli/cli_checks.sh"
trap 'rm -rf "$work"' EXIT
failures=0
py=/usr/bin/python3

# A folder dataset DIR/<class>/*.png written by python (zlib + struct, no extra modules).
make_png() {  # make_png FILE WIDTH HEIGHT VALUE
  "$py" - "$@" <<'PY'
import struct, sys, zlib
path, w, h, v = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
raw = b"".join(b"\x00" + bytes(((v + 7 * x + 13 * y) % 256) for x in range(w)) for y in range(h))
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
open(path, "wb").write(png)
PY
}
make_set() {  # make_set DIR WIDTH HEIGHT
  for c in alpha beta; do
    mkdir -p "$1/$c"
    local base=0
    [ "$c" = alpha ] && base=100
    for k in 0 1 2 3 4 5 6 7; do make_png "$1/$c/img_$k.png" "$2" "$3" $((base + k * 9)); done
  done
}
make_set "$work/good" 8 8
make_set "$work/mixed" 8 8
make_png "$work/mixed/beta/zz_big.png" 16 8 5
make_set "$work/npot" 6 6
make_set "$work/empty" 8 8
mkdir -p "$work/empty/gamma"
make_set "$work/manifest" 8 8
echo '{"format": "hcsl-dataset", "version": 1, "classes": ["alpha", "delta"]}' >"$work/manifest/dataset.json"

# expect_error NAME EXPECTED_REGEX ARGS...   (output dir: $work/out-NAME)
expect_error() {
  local name=$1 pattern=$2
  shift 2
  local out="$work/out-$name"
  check_cli_error "$name" "$pattern" "$out" "$work" -- "$hcsl" -q classify "$@" -o "$out"
}

expect_error mixed_sizes 'mixed/beta/zz_big\.png: image is 16 x 8, expected 8 x 8' train "$work/mixed" -m 8
expect_error not_pow2 'images have 36 pixels, not a power of two.*--pad' train "$work/npot" -m 8
expect_error empty_class "empty/gamma: class folder 'gamma' has no \.png images" train "$work/empty" -m 8
expect_error unknown_class "manifest/dataset\.json: classes\[1\]: unknown class 'delta'" train "$work/manifest" -m 8
expect_error m_too_large 'M = 64 measurements exceed the 63 available rows of the N = 64' train "$work/good" -m 64
expect_error m_zero '^hcsl: error: --measurements: expected an integer >= 1, got 0$' train "$work/good" -m 0
expect_error m_missing 'give --measurements M or --fraction F' train "$work/good"
expect_error m_negative '^hcsl: error: --measurements: expected an integer >= 1, got -3$' train "$work/good" -m -3
expect_error fraction_bad '^hcsl: error: --fraction: expected a number in \(0, 1\], got 1\.5$' train "$work/good" -f 1.5
expect_error typo_path 'no-such-dir: dataset not found' train "$work/no-such-dir" -m 8
expect_error idx_no_labels 'needs its labels file \(--labels FILE\)' train "$work/good/alpha/img_0.png" -m 8
expect_error bad_trainer '^hcsl: error: --trainer: expected one of scg, adam, got sgd$' train "$work/good" -m 8 --trainer sgd

# A good run, then test on it, then errors of test.
if "$hcsl" -q classify train "$work/good" -m 16 --hidden 3 --seed 2 -o "$work/model" >/dev/null 2>"$work/err"; then
  for f in model.json smashed_filter.csv confusion.txt confusion_network.png confusion_smashed_filter.png; do
    [ -s "$work/model/$f" ] || { echo "FAIL train: $f missing"; failures=$((failures + 1)); }
  done
  if "$hcsl" -q classify test "$work/model" "$work/good" --snr-db 20 >"$work/test.txt" 2>&1 &&
     grep -q 'network, test split, image noise at 20 dB' "$work/test.txt"; then
    echo "ok   train + test"
  else
    echo "FAIL test: $(cat "$work/test.txt")"; failures=$((failures + 1))
  fi
  before=$(md5sum "$work/model/model.json")
  if msg=$("$hcsl" -q classify train "$work/good" -m 16 -o "$work/model" 2>&1 >/dev/null); then
    echo "FAIL train_exists: exit code 0"; failures=$((failures + 1))
  elif [ "$before" != "$(md5sum "$work/model/model.json")" ]; then
    echo "FAIL train_exists: model changed"; failures=$((failures + 1))
  else
    echo "ok   train_exists: $msg"
  fi
  expect_error test_wrong_size 'images have 36 pixels \(6 x 6\), the model was trained on 64 \(8 x 8\)' test "$work/model" "$work/npot"
  expect_error test_no_model 'nomodel: model directory not found' test "$work/nomodel" "$work/good"
else
  echo "FAIL good train: $(cat "$work/err")"; failures=$((failures + 1))
fi
# zero padding requested: the 6 x 6 set trains (36 -> 64), and the summary names both N and
# the padded transform length M/N is taken of.
if "$hcsl" -q classify train "$work/npot" -m 8 --pad --hidden 2 -o "$work/padded" >"$work/out" 2>"$work/err" &&
   grep -q 'N = 36 pixels zero-padded to 64, M = 8 (M/N = 8/64 = 0.125, hadamard)' "$work/out"; then
  echo "ok   --pad: $(cat "$work/out" | head -1)"
else
  echo "FAIL --pad: $(cat "$work/out" "$work/err")"; failures=$((failures + 1))
fi
# -v adds timings (stderr); without it there are none.
if "$hcsl" -q -v classify train "$work/good" -m 16 --hidden 3 -o "$work/verbose" >"$work/out" 2>"$work/err" &&
   grep -Eq '^hcsl: timings: reading [0-9.]+ s, measuring [0-9.]+ s, training [0-9.]+ s' "$work/err" &&
   grep -q 'N = 64 pixels, M = 16 (M/N = 0.25, hadamard)' "$work/out" &&
   "$hcsl" -q classify train "$work/good" -m 16 --hidden 3 -o "$work/quiet" >/dev/null 2>"$work/err2" &&
   ! grep -q timings "$work/err2"; then
  echo "ok   -v timings: $(grep timings "$work/err")"
else
  echo "FAIL -v timings: $(cat "$work/err" "$work/err2")"; failures=$((failures + 1))
fi

[ $failures -eq 0 ] && echo "all classify CLI cases passed" || echo "$failures failure(s)"
exit $((failures > 0))
