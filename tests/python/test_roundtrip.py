"""python: simulate -> reconstruct in Python equals the command line's files to the last bit."""
import json
import os

import numpy as np
import pytest

import hcsl

SCENE = "scenes/thesis/bw-two-planes-32.json"


def bits(a):
    """The float32 bit patterns (so -0.0 != 0.0 and NaNs compare by payload)."""
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def same_volume(array, from_vdb):
    """A reconstructed grid against the one volume.vdb holds: OpenVDB stores zero voxels as
    inactive (they read back as +0.0), every other voxel bit for bit."""
    assert array.shape == from_vdb.shape
    nonzero = array != 0
    assert np.array_equal(bits(array[nonzero]), bits(from_vdb[nonzero]))
    assert not np.any(from_vdb[~nonzero])


@pytest.fixture(scope="module")
def cli_run(source_dir, cli, tmp_path_factory):
    """hcsl simulate + hcsl reconstruct of the thesis' 32^3 target (noisy camera, attenuation)."""
    out = tmp_path_factory.mktemp("cli")
    cli("simulate", source_dir / SCENE, "-o", out / "capture")
    cli("reconstruct", out / "capture", "-o", out / "recon")
    return out


@pytest.fixture(scope="module")
def python_run(source_dir):
    scene = hcsl.load_scene(source_dir / SCENE)
    simulation = hcsl.simulate(scene)
    return simulation, hcsl.reconstruct(simulation)


def test_frames_equal_the_cli_capture(cli_run, python_run):
    simulation, _ = python_run
    capture = hcsl.read_capture(cli_run / "capture")
    assert capture.frame_count == simulation.frame_count == 24
    assert np.array_equal(bits(capture.frames), bits(simulation.frames))
    assert len(simulation.dark_frames) == 4
    assert np.array_equal(bits(capture.dark_frames), bits(simulation.dark_frames))
    for i in (0, 23):  # frame(i) of a simulation is a view, of a capture on disk a fresh array
        assert np.array_equal(bits(simulation.frame(i)), bits(capture.frame(i)))
    # Which calls copy (docs/python.md): frame(i) of a simulation is a read-only view of the
    # C++ frame, the stacked frames are a copy, a capture on disk loads a fresh array.
    assert np.shares_memory(simulation.frame(3), simulation.frame(3))
    assert not simulation.frame(3).flags.writeable
    assert not np.shares_memory(simulation.frames, simulation.frame(0))
    assert not np.shares_memory(capture.frame(3), capture.frame(3))
    assert [f["file"] for f in capture.frame_info] == [f["file"] for f in simulation.frame_info]
    # The capture.json the simulation would write is the one the command line wrote.
    assert simulation.capture.to_dict() == json.loads((cli_run / "capture" / "capture.json").read_text())


def test_reconstruction_equals_the_cli_volume(cli_run, python_run):
    _, reconstruction = python_run
    written = hcsl.read_volume(cli_run / "recon" / "volume.vdb")
    assert list(reconstruction.volumes) == ["white"]
    view = reconstruction.volumes["white"]  # a view of the C++ result, the same on every access
    assert np.shares_memory(view, reconstruction.volumes["white"]) and not view.flags.writeable
    for name, volume in reconstruction.volumes.items():
        assert volume.shape == (32, 32, 32) and volume.dtype == np.float32
        assert np.count_nonzero(volume) > 1000
        same_volume(volume, written[name])
    for name, density in reconstruction.densities.items():
        same_volume(density, written[name + "_density"])
    # reconstruction.json: the same but for the capture's directory and the timings.
    report = reconstruction.report
    cli_report = json.loads((cli_run / "recon" / "reconstruction.json").read_text())

    def strip(r):
        if isinstance(r, dict):
            return {k: strip(v) for k, v in r.items() if k not in ("capture", "seconds")}
        if isinstance(r, list):
            return [strip(v) for v in r]
        return r

    assert report["capture"] != cli_report["capture"]  # a temporary directory
    assert strip(report) == strip(cli_report)
    assert report["sets"][0]["solve"]["rows"] == 1024


def test_reconstruct_from_a_directory_and_from_arrays(cli_run, python_run):
    simulation, reconstruction = python_run
    expected = bits(reconstruction.volumes["white"])
    from_dir = hcsl.reconstruct(os.fspath(cli_run / "capture"))
    assert np.array_equal(bits(from_dir.volumes["white"]), expected)
    # The same frames given as arrays (a copy of them) reconstruct to the same bits.
    from_arrays = hcsl.reconstruct(simulation.capture, simulation.frames.copy())
    assert np.array_equal(bits(from_arrays.volumes["white"]), expected)
    # Arrays that differ give a different volume (the arrays are what is reconstructed).
    halved = hcsl.reconstruct(simulation.capture, simulation.frames * 0.5)
    assert not np.array_equal(bits(halved.volumes["white"]), expected)


def test_written_capture_and_reconstruction_read_back(cli_run, python_run, tmp_path):
    simulation, reconstruction = python_run
    simulation.write(tmp_path / "capture")
    for f in simulation.frame_info:  # frames written bit for bit as hcsl simulate writes them
        assert (tmp_path / "capture" / f["file"]).read_bytes() == (
            cli_run / "capture" / f["file"]).read_bytes()
    with pytest.raises(hcsl.IoError):  # no overwrite unless asked
        simulation.write(tmp_path / "capture")
    table = reconstruction.write(tmp_path / "recon")
    assert "relative" in table.lower() or "l2" in table.lower()
    again = hcsl.read_volume(tmp_path / "recon" / "volume.vdb")
    same_volume(reconstruction.volumes["white"], again["white"])
    # evaluate() against the truth: the figures the command line's evaluation.json holds.
    truth = simulation.truth["paper"]
    metrics = hcsl.evaluate(reconstruction.densities["white"], truth)
    cli_evaluation = json.loads((cli_run / "recon" / "evaluation.json").read_text())
    assert cli_evaluation[0]["truth_grid"] == "paper"
    assert metrics == cli_evaluation[0]["metrics"]
    assert 0 <= metrics["relative_l2"] < 1 and 0 < metrics["iou"] <= 1


def test_make_capture_validates_a_dict(python_run):
    simulation, _ = python_run
    description = simulation.capture.to_dict()
    description.pop("ground_truth")
    capture = hcsl.make_capture(description, simulation.frames, simulation.dark_frames)
    assert capture.frame_count == 24
    assert np.array_equal(bits(capture.frames), bits(simulation.frames))
    description["geometry"]["binnning"] = 1
    with pytest.raises(hcsl.ConfigError, match=r"^<dict>:\d+: geometry.*binnning"):
        hcsl.make_capture(description, simulation.frames, simulation.dark_frames)
    with pytest.raises(hcsl.ValueError, match="frames"):
        hcsl.make_capture(simulation.capture.to_dict(), simulation.frames[:3])


def test_stripe_basis_reproduces_the_frames(source_dir):
    # An ideal camera's frame is D * sum_s code_s B(s, .) (twin/stripe_basis.hpp), each
    # superpixel repeated over its 4 x 4 pixels: numpy's product of the codes with the basis
    # must give the twin's frames.
    scene = hcsl.load_scene(source_dir / SCENE, noise=False)
    simulation = hcsl.simulate(scene)
    (basis,) = hcsl.stripe_basis(scene)
    assert basis.shape == (32, 32, 32) and basis.dtype == np.float64 and basis.min() >= 0
    codes = scene.pattern_sets[0]["codes"].astype(np.float64)
    scale = simulation.capture.pattern_sets[0]["dn_per_unit_scattering_depth"]
    expected = scale * np.einsum("ms,shw->mhw", codes, basis)
    frames = simulation.frames
    assert frames.shape == (24, 128, 128)
    assert np.array_equal(frames[:, ::4, ::4], frames[:, 3::4, 3::4])
    assert np.allclose(frames[:, ::4, ::4], expected, rtol=1e-5, atol=1e-6 * expected.max())
    assert expected.max() > 0
