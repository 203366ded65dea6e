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


def python(script, timeout=120):
    """Runs `script` in a fresh /usr/bin/python3 (a crash or a hang fails the test, not pytest)."""
    import os
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=timeout, env=dict(os.environ))


TINY = 'cg.Config(["sample.radius=2.5", "sample.height=6", "loading.clamp_depth=1"])'


@pytest.mark.parametrize("call", [
    "cg.Simulation.__new__(cg.Simulation).step(1)",
    "cg.Simulation.__new__(cg.Simulation).observe()",
    "cg.Simulation.__new__(cg.Simulation).positions",
    "cg.Config.__new__(cg.Config).get('sample.phi')",
    "cg.Config.__new__(cg.Config)['sample.phi'] = 0.5",
    "cg.Sample.__new__(cg.Sample).stats",
    "cg.Sample.__new__(cg.Sample).positions",
    "cg.pack(cg.Config.__new__(cg.Config))",
    "cg.Simulation(cg.Sample.__new__(cg.Sample), cg.Config())",
    "cg.Simulation(cg.pack(c), cg.Config.__new__(cg.Config))",
    "cg.run(cg.Config.__new__(cg.Config), 'x')",
    "cg.Simulation(c, c)",
])
def test_objects_never_initialised_raise_instead_of_crashing(call):
    # Each of these segfaulted (or read garbage: bad_alloc).
    r = python(f"import cgdem as cg\nc = {TINY}\ntry:\n    {call}\n"
               "except TypeError as e:\n    print('TypeError', e)\n")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("TypeError"), r.stdout + r.stderr


def tiny_simulation():
    c = cg.Config(["sample.radius=2.5", "sample.height=6", "loading.clamp_depth=1"])
    return cg.Simulation(cg.pack(c), c), c


def test_advance_to_validates_its_target():
    # Each of these looped for ever, deaf to Ctrl-C.
    sim, _ = tiny_simulation()
    sim.advance_to(0.0005)
    for bad in (float("nan"), float("inf"), -1.0, 1e30, 0.0001):
        with pytest.raises(ValueError, match="strain"):
            sim.advance_to(bad)
    with pytest.raises(ValueError, match="steps"):
        sim.step(10**15)
    steps = sim.step_count
    sim.advance_to(sim.strain)  # where it is: nothing to do
    assert sim.step_count == steps


def test_ctrl_c_interrupts_a_long_call():
    import signal
    import subprocess
    import sys

    script = ("import cgdem as cg\nc = " + TINY + "\nsim = cg.Simulation(cg.pack(c), c)\n"
              "print('ready', flush=True)\nsim.step(10**9)\n")
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "ready"
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert "KeyboardInterrupt" in err, err


def test_a_simulation_shared_by_two_threads_steps_in_turn():
    # Two step() loops (and observe() beside them) segfaulted: the calls now
    # take turns, and the state is that of all their steps one after the other.
    import threading

    sim, c = tiny_simulation()
    errors = []

    def loop(kind):
        try:
            for _ in range(40):
                if kind == "step":
                    sim.step(5)
                else:
                    sim.observe()
                    _ = sim.bonds, sim.positions, sim.stress
        except Exception as e:  # noqa: BLE001 (reported below)
            errors.append(e)

    threads = [threading.Thread(target=loop, args=(k,)) for k in ("step", "step", "observe")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    alone = cg.Simulation(cg.pack(c), c)
    alone.step(400)
    assert sim.step_count == 400
    np.testing.assert_array_equal(sim.positions, alone.positions)


def test_simulation_honours_run_threads():
    c = cg.Config(["sample.radius=2.5", "sample.height=6", "loading.clamp_depth=1",
                   "run.threads=1"])
    assert cg.Simulation(cg.pack(c), c).threads == 1
    c["run.threads"] = 2
    sim = cg.Simulation(cg.pack(c), c)
    assert sim.threads == 2
    with pytest.raises(cg.ConfigError, match="run.threads"):
        c["run.threads"] = 100000


def test_sample_write_refuses_to_replace_a_sample(tmp_path):
    c = cg.Config(["sample.radius=2.5", "sample.height=6", "loading.clamp_depth=1"])
    first = cg.pack(c)
    first.write(tmp_path / "s", c)
    before = (tmp_path / "s" / "particles.csv").read_bytes()
    c["sample.seed"] = 2
    with pytest.raises(cg.InputError, match="already holds a sample"):
        cg.pack(c).write(tmp_path / "s", c)
    assert (tmp_path / "s" / "particles.csv").read_bytes() == before
    cg.pack(c).write(tmp_path / "s", c, overwrite=True)
    assert (tmp_path / "s" / "particles.csv").read_bytes() != before


def test_config_keys_and_strings_are_not_injected(tmp_path):
    c = cg.Config()
    with pytest.raises(cg.ConfigError, match="unknown key"):
        c["sample.phi=0.3 #"] = 0.5
    assert c["sample.phi"] == 0.58
    c["sample.from"] = 'a "quoted" \\ name'
    assert c["sample.from"] == 'a "quoted" \\ name'
    with pytest.raises(cg.InputError, match="out"):
        cg.run(cg.Config(), "")


def test_a_blow_up_raises_and_stops_the_simulation(tmp_path):
    # Two beads at one place (accepted with sample.from_overlap = "accept")
    # make the state non-finite. step() went on over NaN positions.
    rows = ["x,y,z,diameter"] + [f"{i},{j},{k + 0.5},0.98" for i in range(-2, 3)
                                 for j in range(-2, 3) for k in range(6)] + ["0,0,2.5,0.98"]
    (tmp_path / "p.csv").write_text("\n".join(rows) + "\n")
    c = cg.Config([f"sample.from={tmp_path / 'p.csv'}", 'sample.from_overlap="accept"',
                   "loading.clamp_depth=1"])
    sim = cg.Simulation(cg.pack(c), c)
    with pytest.raises(cg.SimulationError, match="non-finite"):
        sim.step(5000)
    with pytest.raises(cg.SimulationError, match="failed earlier"):
        sim.step(1)
    with pytest.raises(cg.SimulationError):
        sim.check_health()


def test_run_reads_a_cut_series_and_no_breaks_as_numbers(tmp_path, run_dir):
    # A cut last line made every column strings; a breaks.csv without rows
    # gave boolean columns.
    import shutil

    d = tmp_path / "r"
    shutil.copytree(run_dir, d)
    text = (d / "series.csv").read_text()
    full = cg.Run(run_dir).series
    (d / "series.csv").write_text(text[:-9])
    series = cg.Run(d).series
    assert series.dtype["stress"] == np.float64 and series.dtype["step"] == np.int64
    np.testing.assert_array_equal(series, full[:-1])
    (d / "breaks.csv").write_text((run_dir / "breaks.csv").read_text().splitlines()[0] + "\n")
    breaks = cg.Run(d).breaks
    assert len(breaks) == 0 and breaks.dtype["strain"] == np.float64
