"""Fixtures of the Python module's tests (tests/python/, run by ctest: tests/CMakeLists.txt).

ctest sets PYTHONPATH to the build tree's python/ folder (where the module hcsl is built),
HCSL_CLI to the hcsl executable of the same build and HCSL_SOURCE_DIR to the source tree.
"""
import os
import pathlib
import subprocess

import pytest

import hcsl  # noqa: F401  (fails the whole run when the module is not importable)

SOURCE_DIR = pathlib.Path(os.environ.get("HCSL_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
CLI = os.environ.get("HCSL_CLI", str(SOURCE_DIR / "build" / "bin" / "hcsl"))


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def cli():
    """Runs the hcsl command line; returns the CompletedProcess (text mode)."""

    def run(*args, check=True):
        result = subprocess.run([CLI, "--quiet", *map(str, args)], capture_output=True, text=True)
        if check and result.returncode != 0:
            raise AssertionError(f"hcsl {' '.join(map(str, args))} failed: {result.stderr}")
        return result

    return run


def cli_error(result):
    """The message of a failed command: its one stderr line without 'hcsl: error: '."""
    assert result.returncode == 1, result
    line = result.stderr.strip()
    assert line.startswith("hcsl: error: "), line
    return line[len("hcsl: error: "):]
