"""Shared fixtures: the cgdem program and one small finished, analysed run."""

import os
import pathlib
import subprocess

import pytest

BINARY = os.environ.get("CGDEM_BINARY", str(pathlib.Path(__file__).parents[2] / "build" / "cgdem"))

SMALL = [
    "--set", "sample.radius=3", "--set", "sample.height=6",
    "--set", "loading.velocity=1e-3", "--set", "loading.final_strain=0.03",
    "--set", "output.snapshots=[0.0, 0.005, 0.03]", "--set", "run.threads=1",
]


def cgdem(*args, check=True):
    """Runs the cgdem program; returns the CompletedProcess."""
    return subprocess.run([BINARY, *args], capture_output=True, text=True, check=check)


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("run") / "r"
    cgdem("run", *SMALL, "--out", str(d))
    cgdem("analyze", "--no-figures", str(d))
    return d
