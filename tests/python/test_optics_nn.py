"""python: optics design figures and sweeps as dicts (equal to the command line's sweep.json),
and compressive measurement / classification of images (nn/)."""
import json
import math
import re

import numpy as np
import pytest

import hcsl

SWEEP = "scenes/optics/grating-lens-sweep.json"
PROJECTOR = "scenes/optics/thesis-projector.json"


def json_value(v):
    """A Python figure as sweep.json stores it (non-finite numbers as null, tuples as lists)."""
    if isinstance(v, (tuple, list)):
        return [json_value(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def test_sweep_equals_the_cli_sweep_json(source_dir, cli, tmp_path):
    cli("optics", "sweep", source_dir / SWEEP, "-o", tmp_path / "sweep", "--no-plots")
    expected = json.loads((tmp_path / "sweep" / "sweep.json").read_text())["designs"]
    designs = hcsl.optics_sweep(source_dir / SWEEP)
    assert len(designs) == len(expected) == 60
    for got, want in zip(designs, expected):
        for key, value in want.items():
            assert json_value(got[key]) == value, (got["design"], key)
    assert sorted(d["rank"] for d in designs) == list(range(1, 61))
    # From a dict: the same designs (the projector file resolves against base_dir).
    document = hcsl.read_config(source_dir / SWEEP)
    document["parameters"] = {"slit.width_um": [10, 200]}
    two = hcsl.optics_sweep(document, base_dir=(source_dir / SWEEP).parent)
    assert [d["parameters"] for d in two] == [{"slit.width_um": 10}, {"slit.width_um": 200}]
    # A wider slit cannot resolve better (slit-limited resolution grows with the width).
    assert two[1]["slit_limited_nm"] > two[0]["slit_limited_nm"]


def test_report_matches_the_cli_report(source_dir, cli):
    text = cli("optics", "report", source_dir / PROJECTOR).stdout
    report = hcsl.optics_report(source_dir / PROJECTOR)
    median, worst = map(float, re.search(r"median ([\d.]+) nm, worst ([\d.]+) nm", text).groups())
    assert round(report["resolution_median_nm"], 2) == median
    assert round(report["resolution_max_nm"], 2) == worst
    assert f"{report['stripes']} independent stripes" in text
    curves = report["curves"]
    assert len(curves["wavelength_nm"]) == len(curves["resolution_nm"]) > 10
    with pytest.raises(hcsl.ConfigError, match=r"^<dict>:\d+: "):
        hcsl.optics_report({"nonsense": 1})


def test_hadamard_measurement_is_orthonormal():
    # Phi's rows are orthonormal rows of H / sqrt(N): with all N - 1 non-DC rows,
    # |y|^2 = |x|^2 - (sum x)^2 / N (Parseval minus the DC row), an independent closed form.
    rng = np.random.default_rng(3)
    images = rng.random((5, 8, 8), dtype=np.float32)
    y = hcsl.measure(images, 63, seed=7)
    assert y.shape == (5, 63) and y.dtype == np.float64
    x = images.reshape(5, 64).astype(np.float64)
    expected = (x ** 2).sum(axis=1) - x.sum(axis=1) ** 2 / 64
    assert np.allclose((y ** 2).sum(axis=1), expected, rtol=1e-6)
    # Each image is measured on its own: measuring one alone gives its row.
    assert np.array_equal(hcsl.measure(images[2:3], 63, seed=7)[0], y[2])
    with pytest.raises(hcsl.ValueError):
        hcsl.measure(images, 64, seed=7)  # more than N - 1 rows without the DC row


def test_classify_equals_the_cli(cli, tmp_path):
    # Two classes of 8 x 8 images: a bright left half or a bright right half, plus noise.
    rng = np.random.default_rng(11)
    rows = []
    for k in range(80):
        label = k % 2
        image = rng.random((8, 8)) * 40
        image[:, (0 if label == 0 else 4):(4 if label == 0 else 8)] += 150
        rows.append(",".join(f"{v:.1f}" for v in image.ravel()) + f",{label}")
    data_file = tmp_path / "halves.csv"
    data_file.write_text("\n".join(rows) + "\n")
    cli("classify", "train", data_file, "-m", "8", "--hidden", "4", "-o", tmp_path / "model")
    cli("classify", "test", tmp_path / "model", data_file, "--split", "all", "-o", tmp_path / "test")
    results = json.loads((tmp_path / "test" / "results.json").read_text())
    data = hcsl.read_dataset(data_file)
    model = hcsl.read_model(tmp_path / "model")
    assert data["images"].shape == (80, 8, 8) and model.measurements == 8
    for method, key in (("network", "network"), ("smashed", "smashed_filter")):
        predicted = model.classify(data["images"], method=method)
        assert predicted.shape == (80,)
        assert int((predicted == data["labels"]).sum()) == results[key]["correct"]
    assert results["network"]["correct"] >= 70  # the halves are easy to tell apart
