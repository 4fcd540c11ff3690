#!/usr/bin/env python3
"""hcsl's compressive classifiers on sklearn's digits against an independent sklearn reference.

For each M and seed: `hcsl classify train digits.csv.gz -m M --hidden H --seed S
--export-measurements FILE` writes every sample's Walsh-Hadamard measurements with the split hcsl
used; this script fits on exactly the same training measurements
  - MLPClassifier(hidden_layer_sizes=(H,), activation='tanh', solver='lbfgs') on the inputs
    scaled to [-1, 1] by MinMaxScaler fit on the training rows (as hcsl's mapminmax), and
  - KNeighborsClassifier(n_neighbors=1) on the raw measurements (= the smashed filter),
and compares test accuracies with hcsl's (read from MODEL/model.json). A single 269-sample test
split is noisy (one sample = 0.37 points), so accuracies are averaged over the seeds; the test
fails (exit 1) when hcsl's mean network or smashed-filter accuracy is more than --tolerance
points below the reference's mean at any M. Exit 77 (skipped) when sklearn is missing.
Usage: classify_sklearn_check.py --hcsl BUILD/bin/hcsl [--measurements 16 32] [--seeds 1 2 3]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

try:
    import numpy as np
    from sklearn.neighbors import KNeighborsClassifier
    from sklearn.neural_network import MLPClassifier
    from sklearn.preprocessing import MinMaxScaler
    import sklearn
except ImportError as e:  # pragma: no cover
    print(f"skipped: {e} (install python3-sklearn)")
    sys.exit(77)

DIGITS = os.path.join(os.path.dirname(sklearn.__file__), "datasets", "data", "digits.csv.gz")


def load_measurements(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    assert header[:3] == ["index", "split", "label"], header
    split = np.array([r[1] for r in rows])
    label = np.array([int(r[2]) for r in rows])
    y = np.array([[float(v) for v in r[3:]] for r in rows])
    return split, label, y


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hcsl", required=True)
    ap.add_argument("--dataset", default=DIGITS)
    ap.add_argument("--measurements", type=int, nargs="+", default=[16, 32])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--hidden", type=int, default=10)
    ap.add_argument("--tolerance", type=float, default=2.0, help="points")
    ap.add_argument("--json", help="also write the table as JSON here")
    args = ap.parse_args()
    if not os.path.exists(args.dataset):
        print(f"skipped: {args.dataset} not found")
        return 77
    results = []
    failed = False
    print(f"sklearn {sklearn.__version__}, dataset {args.dataset}, hidden {args.hidden}")
    print(f"{'M':>4} {'seed':>4} {'hcsl net':>9} {'sk MLP':>7} {'hcsl SF':>8} {'sk 1-NN':>8}")
    with tempfile.TemporaryDirectory() as tmp:
        for m in args.measurements:
            per = []
            for seed in args.seeds:
                model = os.path.join(tmp, f"model-{m}-{seed}")
                csv = os.path.join(tmp, f"meas-{m}-{seed}.csv")
                cmd = [args.hcsl, "-q", "classify", "train", args.dataset, "-m", str(m), "--hidden",
                       str(args.hidden), "--seed", str(seed), "-o", model, "--export-measurements", csv]
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
                with open(os.path.join(model, "model.json")) as f:
                    metrics = json.load(f)["metrics"]
                net = 100 * metrics["network"]["test_accuracy"]
                sf = 100 * metrics["smashed_filter"]["test_accuracy"]
                split, label, y = load_measurements(csv)
                tr, te = split == "train", split == "test"
                scaler = MinMaxScaler(feature_range=(-1, 1)).fit(y[tr])
                mlp = MLPClassifier(hidden_layer_sizes=(args.hidden,), activation="tanh",
                                    solver="lbfgs", max_iter=2000, random_state=seed)
                mlp.fit(scaler.transform(y[tr]), label[tr])
                ref_net = 100 * mlp.score(scaler.transform(y[te]), label[te])
                knn = KNeighborsClassifier(n_neighbors=1).fit(y[tr], label[tr])
                ref_sf = 100 * knn.score(y[te], label[te])
                print(f"{m:>4} {seed:>4} {net:>9.2f} {ref_net:>7.2f} {sf:>8.2f} {ref_sf:>8.2f}")
                per.append((net, ref_net, sf, ref_sf))
            mean = np.mean(np.array(per), axis=0)
            ok_net = mean[0] >= mean[1] - args.tolerance
            ok_sf = mean[2] >= mean[3] - args.tolerance
            print(f"{m:>4} mean {mean[0]:>9.2f} {mean[1]:>7.2f} {mean[2]:>8.2f} {mean[3]:>8.2f}"
                  f"  network {'ok' if ok_net else 'FAIL'}, smashed filter {'ok' if ok_sf else 'FAIL'}")
            failed |= not (ok_net and ok_sf)
            results.append({"measurements": m, "seeds": args.seeds,
                            "hcsl_network": mean[0], "sklearn_mlp": mean[1],
                            "hcsl_smashed_filter": mean[2], "sklearn_1nn": mean[3],
                            "per_seed": per})
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"hidden": args.hidden, "tolerance_points": args.tolerance,
                       "results": results}, f, indent=1)
    print("FAIL" if failed else "PASS", f"(rule: hcsl mean >= sklearn mean - {args.tolerance} points)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
