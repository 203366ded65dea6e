"""The Python package against the command line: same files, same numbers,
same errors (as exceptions naming the key)."""

import json
import pathlib

import numpy as np
import pytest

from conftest import SMALL, cgdem as cli

cg = pytest.importorskip("cgdem")


def small_config():
    sets = [SMALL[k + 1] for k in range(0, len(SMALL), 2)]
    return cg.Config(sets)


@pytest.fixture(scope="module")
def api_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("api") / "r"
    summary = cg.run(small_config(), d)
    return d, summary


def test_run_writes_the_bytes_of_the_command_line(api_run, run_dir):
    d, summary = api_run
    assert summary["status"] == "completed"
    for f in ("series.csv", "breaks.csv", "sample/particles.csv", "sample/bonds.csv",
              "config.toml"):
        assert (d / f).read_bytes() == (run_dir / f).read_bytes(), f


def test_simulation_views_match_the_files(run_dir):
    config = small_config()
    sample = cg.pack(config)
    sim = cg.Simulation(sample, config)
    # The initial state is the sample's, in the engine's order (ids map it).
    parts = np.genfromtxt(run_dir / "sample" / "particles.csv", names=True, delimiter=",")
    order = np.argsort(sim.ids)
    np.testing.assert_array_equal(sim.ids[order], parts["id"].astype(int))
    np.testing.assert_array_equal(sim.positions[order], np.c_[parts["x"], parts["y"], parts["z"]])
    np.testing.assert_array_equal(sim.diameters[order], parts["diameter"])
    assert not sim.positions.flags.writeable
    with pytest.raises(ValueError):
        sim.positions[0, 0] = 1.0
    # A row of series.csv is observe() at its step.
    series = np.genfromtxt(run_dir / "series.csv", names=True, delimiter=",")
    row = series[len(series) // 2]
    sim.step(int(row["step"]) - sim.step_count)
    o = sim.observe()
    for key in ("strain", "stress", "stress_mpa", "intact_bonds", "kinetic_energy"):
        assert o[key] == pytest.approx(row[key], rel=1e-9, abs=1e-300), key
    # The breaks so far are those of breaks.csv up to this step.
    breaks = np.atleast_1d(np.genfromtxt(run_dir / "breaks.csv", names=True, delimiter=","))
    done = breaks[breaks["step"] <= row["step"]]
    np.testing.assert_allclose(np.sort(sim.breaks["strain"]), np.sort(done["strain"]), rtol=1e-9)
    assert len(sim.bonds["i"]) == o["intact_bonds"]


def test_config_reads_and_sets_keys_like_the_command_line():
    c = cg.Config()
    assert c["sample.phi"] == 0.58
    c["sample.radius"] = "1 mm"  # units as on the command line
    assert c["sample.radius"] == pytest.approx(1e-3 / 0.0002009)
    c.set("loading.ends", "platens")
    assert c["loading.ends"] == "platens"
    assert "radius" in c.toml() and c.overrides[-1] == 'loading.ends="platens"'


@pytest.mark.parametrize("key, value, named", [
    ("sample.phi", 2.0, "sample.phi"),
    ("sample.radius", "2 kg", "sample.radius"),
    ("sample.protocol", "grw", "compress-expand"),
    ("sample.nonsense", 1, "sample.nonsense"),
])
def test_config_errors_are_exceptions_naming_the_key(key, value, named):
    c = cg.Config()
    before = c.toml()
    with pytest.raises(cg.ConfigError, match=named):
        c.set(key, value)
    assert c.toml() == before  # unchanged


def test_every_error_path_is_an_exception(tmp_path, api_run):
    d, _ = api_run
    with pytest.raises(cg.ConfigError, match="a directory"):
        cg.Config.load(tmp_path)
    with pytest.raises(cg.ConfigError, match="run.dt_fraction"):
        c = small_config()
        c["run.dt_fraction"] = 10
        cg.Simulation(cg.pack(c), c)
    with pytest.raises(cg.InputError, match="already holds a run"):
        cg.run(small_config(), d)
    cut = tmp_path / "cut"
    cut.mkdir()
    for f in ("particles.csv", "bonds.csv", "sample.json"):
        (cut / f).write_bytes((d / "sample" / f).read_bytes())
    (cut / "bonds.csv").write_bytes((d / "sample" / "bonds.csv").read_bytes()[:-7])
    with pytest.raises(cg.InputError, match="truncated"):
        cg.read_sample(cut, small_config())
    assert issubclass(cg.ConfigError, ValueError) and issubclass(cg.SimulationError, RuntimeError)


def test_run_reader_and_figures(run_dir):
    import matplotlib

    matplotlib.use("Agg")
    run = cg.Run(run_dir)
    series = run.series
    assert series["strain"][-1] == pytest.approx(run.summary["final_strain"])
    assert run.config["sample"]["radius"] == 3
    assert run.analysis["files"]
    assert run.snapshot(0).shape == (run.summary["n_particles"],)
    for plot in (cg.plot_stress_strain, cg.plot_activity, cg.plot_breaks):
        ax = plot(run)
        assert ax.has_data(), plot.__name__
    with pytest.raises(FileNotFoundError):
        cg.Run(pathlib.Path(run_dir) / "sample")
    pd = pytest.importorskip("pandas")
    frame = run.frame("series")
    assert isinstance(frame, pd.DataFrame) and len(frame) == len(series)
    np.testing.assert_array_equal(frame["stress_mpa"].to_numpy(), series["stress_mpa"])
    assert len(run.frame("activity")) > 0


def test_resume_of_a_completed_run_returns_its_summary(tmp_path):
    # Its checkpoint lies at the final step, whose strain is just past
    # loading.final_strain; so does its peak while the stress still rises.
    c = small_config()
    c["loading.final_strain"] = 0.01
    summary = cg.run(c, tmp_path / "r")
    assert summary["peak_strain"] > 0.01
    again = cg.resume(tmp_path / "r")
    assert again["status"] == "completed"
    assert again["peak_stress"] == summary["peak_stress"]
    assert again["steps"] == summary["steps"]
