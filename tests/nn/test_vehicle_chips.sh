#!/usr/bin/env bash
# Synthetic vehicle chips (hcsl dataset vehicles, 364 x 64 x 64, 196/86/82): the network must
# classify clean chips with >= 99 % mean test accuracy at M/N = 0.1 (10 hidden, SCG, 5 seeds:
# measurement, split and weights change with the seed); the 10 dB and 20 dB curves and the
# smashed filter at every point must be produced. Usage: test_vehicle_chips.sh HCSL_BINARY
set -u
hcsl=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$hcsl" -q dataset vehicles --kind chips --seed 1 -o "$work/chips" >/dev/null || { echo "FAIL: dataset"; exit 1; }
"$hcsl" -q classify sweep "$work/chips" --fractions 0.1 --hidden 10 --snr-db 10,20 --repeats 5 \
  -o "$work/sweep" || { echo "FAIL: sweep"; exit 1; }
/usr/bin/python3 - "$work/sweep/sweep.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def mean(method, snr):
    a = [float(r["accuracy"]) for r in rows if r["method"] == method and r["snr_db"] == snr]
    assert len(a) == 5, (method, snr, len(a))
    return 100 * sum(a) / len(a)
net, sf = mean("network", "inf"), mean("smashed_filter", "inf")
print(f"clean: network {net:.2f} %, smashed filter {sf:.2f} %")
for snr in ("20", "10"):
    print(f"{snr} dB: network {mean('network', snr):.2f} %, smashed filter {mean('smashed_filter', snr):.2f} %")
if net < 99.0:
    print(f"FAIL: network {net:.2f} % < 99 % on clean chips at M/N = 0.1")
    sys.exit(1)
print("PASS")
PY
