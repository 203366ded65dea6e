#!/usr/bin/python3
"""Stress-strain curves of several cgdem runs in one figure.

Usage: /usr/bin/python3 python/plot_runs.py RUN_DIR [RUN_DIR ...] --out FIG.png
Each curve is labelled with the run's packing fraction and seed (from sample/sample.json).
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_series(run):
    path = os.path.join(run, "series.csv")
    with open(path) as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    header = lines[0].strip().split(",")
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return {h: data[:, k] for k, h in enumerate(header)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for run in a.runs:
        s = read_series(run)
        label = os.path.basename(os.path.normpath(run))
        try:
            with open(os.path.join(run, "sample", "sample.json")) as f:
                meta = json.load(f)
            label = f"$\\phi$ = {meta['packing_fraction']:.3f}, seed {meta['seed']}"
        except (OSError, KeyError, ValueError):
            pass
        ax.plot(s["strain"], s["stress_mpa"], label=label)
    ax.set_xlabel("strain $\\varepsilon$")
    ax.set_ylabel("stress $\\sigma$ (MPa)")
    ax.set_yscale("log")
    ax.set_ylim(bottom=1e-3)
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=150)


if __name__ == "__main__":
    main()
