#!/usr/bin/env bash
# The Python module after `cmake --install`: installed into a fresh prefix, it imports from there
# (and only from there) and works. Usage: test_install.sh CMAKE BUILD_DIR INSTALL_SUBDIR PYTHON
set -euo pipefail
cmake=$1 build=$2 subdir=$3 python=$4
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
"$cmake" --install "$build" --prefix "$prefix" --component python >/dev/null
[ -n "$(ls "$prefix/$subdir"/hcsl*.so 2>/dev/null)" ] || { echo "FAIL: no hcsl*.so in $prefix/$subdir"; exit 1; }
cd "$prefix"
PYTHONPATH="$prefix/$subdir" "$python" - "$prefix" <<'PY'
import sys
import hcsl
assert hcsl.__file__.startswith(sys.argv[1]), hcsl.__file__
m = hcsl.measure([[[1.0, 2.0], [3.0, 4.0]]], 3)
assert m.shape == (1, 3), m.shape
print("installed module", hcsl.__file__, "version", hcsl.__version__)
PY
