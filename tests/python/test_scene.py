"""python: scenes load from a path or a dict, and errors carry the command line's messages."""
import json

import numpy as np
import pytest

import hcsl
from conftest import cli_error

SCENE = "scenes/thesis/bw-two-planes-32.json"


def test_scene_loads_from_path_with_truth_views(source_dir):
    scene = hcsl.load_scene(source_dir / SCENE)
    assert scene.voxels == [32, 32, 32]
    assert scene.integrator == "aligned"
    truth = scene.truth
    assert list(truth) == [m["name"] for m in scene.materials]
    grid = next(iter(truth.values()))
    assert grid.shape == (32, 32, 32) and grid.dtype == np.float32
    # A view of the scene's grid: no copy, read-only, the same memory on every access.
    again = next(iter(scene.truth.values()))
    assert np.shares_memory(grid, again)
    assert not grid.flags.writeable
    assert grid.max() > 0


def test_scene_from_a_dict_equals_the_file(source_dir):
    path = source_dir / SCENE
    document = hcsl.read_config(path)
    from_file = hcsl.load_scene(path)
    from_dict = hcsl.load_scene(document, base_dir=path.parent)
    assert from_dict.file == "<dict>"
    for name, grid in from_file.truth.items():
        assert np.array_equal(grid.view(np.uint32), from_dict.truth[name].view(np.uint32))
    # A changed key changes the scene (the dict is what is read).
    document["volume"]["voxels"] = [16, 16, 16]
    assert hcsl.load_scene(document, base_dir=path.parent).voxels == [16, 16, 16]
    assert hcsl.validate_scene(document)["voxels"] == [16, 16, 16]


def typo_scene(source_dir):
    """The shipped scene with one misspelt key: 'thikness_mm' for 'thickness_mm'."""
    document = hcsl.read_config(source_dir / SCENE)
    text = json.dumps(document, indent=2)
    assert '"thickness_mm"' in text
    return json.loads(text.replace('"thickness_mm"', '"thikness_mm"', 1))


def test_config_error_carries_the_cli_message(source_dir, cli, tmp_path):
    document = typo_scene(source_dir)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(document, indent=2) + "\n")
    expected = cli_error(cli("simulate", bad, "-o", tmp_path / "out", check=False))
    assert "thikness_mm" in expected and "a typo?" in expected
    with pytest.raises(hcsl.ConfigError) as from_file:
        hcsl.load_scene(bad)
    assert str(from_file.value) == expected
    assert from_file.value.file == str(bad)
    assert expected.startswith(f"{bad}:{from_file.value.line}: {from_file.value.key_path}: ")
    assert from_file.value.line > 0
    # The same dict in memory: the same text with '<dict>' for the file (lines of
    # json.dumps(d, indent=2), which is what the file holds).
    with pytest.raises(hcsl.ConfigError) as from_dict:
        hcsl.load_scene(document)
    assert str(from_dict.value) == expected.replace(str(bad), "<dict>", 1)
    assert from_dict.value.line == from_file.value.line
    assert isinstance(from_dict.value, hcsl.Error) and isinstance(from_dict.value, RuntimeError)


def test_io_and_value_errors_are_typed(source_dir, cli, tmp_path):
    missing = tmp_path / "missing.json"
    expected = cli_error(cli("simulate", missing, "-o", tmp_path / "out", check=False))
    with pytest.raises(hcsl.IoError) as e:
        hcsl.load_scene(missing)
    assert str(e.value) == expected and e.value.path == str(missing)
    assert isinstance(e.value, OSError) and isinstance(e.value, hcsl.Error)
    with pytest.raises(hcsl.IoError, match="capture directory not found"):
        hcsl.read_capture(tmp_path / "no-such-capture")


def test_bad_option_is_a_value_error(source_dir):
    scene = hcsl.load_scene(source_dir / SCENE, noise=False)
    capture = hcsl.simulate(scene).capture
    with pytest.raises(hcsl.ValueError, match="epsilon"):
        hcsl.reconstruct(capture, epsilon=-1.0)
    with pytest.raises(ValueError, match="solver"):
        hcsl.reconstruct(capture, solver="l2")
    with pytest.raises(TypeError):
        hcsl.load_scene(42)
