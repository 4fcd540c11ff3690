#!/usr/bin/env bash
# Installs the Debian 12 packages hcsl needs to build and test. Idempotent: quiet and
# quick when everything is already present. Run as root, or with sudo available.
#   tools/install-deps.sh          what `make test` / `make demo` need
#   tools/install-deps.sh --fuzz   that, plus clang and libFuzzer for `make fuzz` (CI's fuzz step)
#   tools/install-deps.sh --format clang-format only (CI's formatting check)
set -euo pipefail

packages=(
  cmake ninja-build g++ make pkg-config
  libembree-dev libopenvdb-dev libboost-iostreams-dev libassimp-dev
  libopenexr-dev libimath-dev libglm-dev libeigen3-dev libtbb-dev
  doctest-dev libcli11-dev nlohmann-json3-dev libpng-dev libfmt-dev
  libglpk-dev
  libmatio-dev
  python3 python3-numpy python3-matplotlib python3-sklearn
  python3-dev pybind11-dev python3-pybind11 python3-pytest
  parallel
)
# The libFuzzer build (make fuzz, tools/run-fuzzers.sh): clang 14 and its runtime libraries
# (libFuzzer, ASan, UBSan).
fuzz_packages=(clang libclang-rt-14-dev)
case "${1:-}" in
  "") ;;
  --fuzz) packages+=("${fuzz_packages[@]}") ;;
  --format) packages=(clang-format) ;;
  *) echo "install-deps: unknown option '$1' (expected nothing, --fuzz or --format)" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}" >&2
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to apt-get install ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
