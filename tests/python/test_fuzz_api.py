"""A fuzz of the Python module's API: random calls with wrong types and
values on Config, pack, Sample, Simulation, run and Run, and two threads on
one Simulation. The calls run in a child interpreter (a segfault there fails
this test instead of killing pytest); every failure must be a Python
exception, never a signal, and the seed is fixed so that a failure repeats."""

import subprocess
import sys

import pytest

pytest.importorskip("cgdem")

SCRIPT = r'''
import math, os, random, sys, threading, traceback
import cgdem as cg

rng = random.Random(int(sys.argv[2]))
tmp = sys.argv[1]
os.chdir(tmp)  # names such as "x" are relative paths: whatever they make stays in tmp
small = ["sample.radius=2.5", "sample.height=6", "loading.clamp_depth=1",
         "loading.final_strain=0.002", "output.checkpoint_interval=0.001", "run.threads=1"]
good = cg.Config(small)       # never changed: runs stay short
fuzzed = cg.Config(small)     # the target of the random sets
sample = cg.pack(good)
sim = cg.Simulation(sample, good)
open(os.path.join(tmp, "a_file"), "w").write("not a directory\n")

# Values of every wrong kind, and a few right ones; no count of steps or
# strain that is valid but long (the fuzz is about refusals, not runs).
pool = [None, True, 0, 1, -1, 3, 10**13, 2**64, 2**70, -2**70, 0.0, -0.0, 1e-4, 0.001, -1.0,
        1e300, -1e300, float("nan"), float("inf"), float("-inf"), "", "x", "a=b", "1e", "\t\xe9",
        "sample.phi", "sample.phi=0.3 #", "loading.velocity", "run.threads", "[sweep]",
        '"quoted"', "sample.from", b"bytes", bytearray(b"\xff"), [], [1, 2], ["sample.phi=0.5"],
        ["nope=1"], ["sample.phi=nan"], (1,), {}, {"a": 1}, object(), 1j, good, fuzzed, sample,
        sim, cg.Config.__new__(cg.Config), cg.Sample.__new__(cg.Sample),
        cg.Simulation.__new__(cg.Simulation), tmp, os.path.join(tmp, "a_file"),
        os.path.join(tmp, "new"), os.path.join(tmp, "t\tab\xe9"), "/proc/no/such", "/"]
keys = ["sample.phi", "sample.seed", "loading.velocity", "loading.final_strain",
        "loading.clamp_depth", "run.threads", "sample.from", "output.snapshots", "material.nope"]

def any_():
    return rng.choice(pool)

def key():
    return rng.choice(keys) if rng.random() < 0.6 else any_()

def out_dir():
    return os.path.join(tmp, "o%d" % rng.randrange(6)) if rng.random() < 0.5 else any_()

calls = [
    lambda: cg.Config(any_()),
    lambda: cg.Config.load(any_(), any_()),
    lambda: cg.Config.load(os.path.join(tmp, "a_file")),
    lambda: fuzzed.get(key()),
    lambda: fuzzed.set(key(), any_()),
    lambda: fuzzed.__setitem__(key(), any_()),
    lambda: fuzzed[key()],
    lambda: fuzzed.toml(),
    lambda: fuzzed.overrides,
    lambda: cg.pack(any_()),
    lambda: cg.pack(good if rng.random() < 0.3 else fuzzed),
    lambda: cg.read_sample(any_(), any_()),
    lambda: sample.write(out_dir(), any_()),
    lambda: sample.write(out_dir(), good),
    lambda: getattr(sample, rng.choice(["positions", "diameters", "ids", "bonds", "stats"])),
    lambda: cg.Simulation(any_(), any_()),
    lambda: cg.Simulation(sample, any_()),
    lambda: sim.step(any_()),
    lambda: sim.step(rng.choice([0, 1, 2, 3])),
    lambda: sim.advance_to(any_()),
    lambda: sim.observe(),
    lambda: sim.check_health(),
    lambda: getattr(sim, rng.choice(["strain", "time", "step_count", "dt", "threads", "stress",
                                     "ids", "positions", "velocities", "angular_velocities",
                                     "forces", "diameters", "bonds", "breaks"])),
    lambda: cg.run(any_(), any_()),
    lambda: cg.run(good, out_dir(), sample=any_(), overwrite=any_()),
    lambda: cg.resume(any_()),
    lambda: cg.resume(out_dir()),
    lambda: cg.Run(any_()),
    lambda: cg.Run(out_dir()).series,
    lambda: cg.Run(out_dir()).breaks,
    lambda: cg.Run(out_dir()).summary,
]

raised = {}
def attempt(f):
    try:
        f()
    except Exception as e:  # every refusal must be a Python exception
        raised[type(e).__name__] = raised.get(type(e).__name__, 0) + 1

for _ in range(200):
    attempt(rng.choice(calls))

# Two threads on one Simulation, each making random calls on it.
def worker(seed):
    r = random.Random(seed)
    for _ in range(30):
        attempt(r.choice([lambda: sim.step(r.choice([1, 2, -1, 2**70, None, "3"])),
                          lambda: sim.observe(), lambda: sim.positions, lambda: sim.bonds,
                          lambda: sim.advance_to(r.choice([float("nan"), -1.0, sim.strain])),
                          lambda: sim.check_health(), lambda: sim.stress]))
threads = [threading.Thread(target=worker, args=(k,)) for k in (1, 2)]
for t in threads:
    t.start()
for t in threads:
    t.join()
print("done", sorted(raised.items()), flush=True)
'''


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_random_api_calls_raise_python_exceptions_and_never_crash(tmp_path, seed):
    r = subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path), str(seed)],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    # A negative status is death by a signal (SIGSEGV, SIGABRT): never allowed.
    assert r.returncode == 0, f"status {r.returncode}\n{r.stdout}\n{r.stderr[-4000:]}"
    assert r.stdout.startswith("done"), r.stdout + r.stderr[-4000:]
    assert "Error" in r.stdout  # the fuzz did reach refusals


def test_sample_write_to_an_empty_name_writes_nothing(tmp_path, monkeypatch):
    # It raised a bare filesystem error after leaving cgdem.lock in the
    # working directory.
    import cgdem as cg

    monkeypatch.chdir(tmp_path)
    c = cg.Config(["sample.radius=2.5", "sample.height=6", "loading.clamp_depth=1"])
    s = cg.pack(c)
    with pytest.raises(Exception, match="dir must name a directory"):
        s.write("", c)
    assert list(tmp_path.iterdir()) == []
