"""Every CSV table of a run opens in numpy and pandas without options."""

import numpy as np
import pytest


def tables(run_dir):
    files = sorted(run_dir.rglob("*.csv"))
    assert len(files) >= 8, files  # series, breaks, particles, bonds, index, analysis tables
    return files


def test_every_table_starts_with_its_header(run_dir):
    for f in tables(run_dir):
        first = f.read_text().splitlines()[0]
        assert not first.startswith("#"), f
        assert "," in first or f.stat().st_size > 0, f


def test_numpy_genfromtxt_reads_every_table(run_dir):
    for f in tables(run_dir):
        lines = f.read_text().splitlines()
        header = lines[0].split(",")
        data = np.genfromtxt(f, names=True, delimiter=",", dtype=None, encoding=None)
        assert list(data.dtype.names) == header, f
        assert np.atleast_1d(data).shape[0] == len(lines) - 1, f


def test_pandas_reads_every_table(run_dir):
    pd = pytest.importorskip("pandas")
    for f in tables(run_dir):
        lines = f.read_text().splitlines()
        frame = pd.read_csv(f)
        assert list(frame.columns) == lines[0].split(","), f
        assert len(frame) == len(lines) - 1, f


def test_series_values_and_metadata(run_dir):
    import json

    s = np.genfromtxt(run_dir / "series.csv", names=True, delimiter=",")
    assert s["strain"][0] == 0.0
    assert s["strain"][-1] == pytest.approx(0.03, rel=1e-3)  # the last step passes it
    meta = json.loads((run_dir / "series.meta.json").read_text())
    # stress_mpa is stress times the unit of stress the metadata states.
    np.testing.assert_allclose(s["stress_mpa"], s["stress"] * meta["units"]["stress_mpa"], rtol=1e-8)
