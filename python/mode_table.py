#!/usr/bin/python3
"""Tabulates the failure evidence of analysed runs (`cgdem analyze RUN` first)
and, with --figures, draws the mode map of a set of runs over phi and seeds.

    /usr/bin/python3 python/mode_table.py RUN... [--by-phi] [--figures DIR]

One Markdown row per run: the initial modulus (a line through the series from
strain 0.001 to 0.008), the peak and its strain, how far the stress falls
within one peak strain after the peak and by the end, the stress drops (with
a burst of breaks, with an entropy dip), the lowest entropy of the breaks,
the layer the anti-crack detector chose (its initial heights, width, contrast,
significance and the jump of the residual displacement as a share of the
shortening), its onset and spanning strains, the change of the median local
packing fraction, the mode. --by-phi adds the modes and the means and standard
deviations over the seeds at each phi, and power laws of E and sigma_p in
Z phi with the spread of their exponents over 2000 resamples of the seeds.
"""
import argparse
import json
import os
import tomllib
from collections import defaultdict

import numpy as np


def initial_modulus(run, lo=0.001, hi=0.008):
    s = np.genfromtxt(os.path.join(run, "series.csv"), delimiter=",", names=True)
    m = (s["strain"] >= lo) & (s["strain"] <= hi)
    return float(np.polyfit(s["strain"][m], s["stress_mpa"][m], 1)[0]) if m.sum() >= 3 else np.nan


def target_phi(run, measured):
    """sample.phi of the run's configuration (the axis of a study), else the measured phi."""
    try:
        with open(os.path.join(run, "config.toml"), "rb") as f:
            return float(tomllib.load(f)["sample"]["phi"])
    except (OSError, KeyError, ValueError, tomllib.TOMLDecodeError):
        return measured


def num(x):
    return np.nan if x is None else float(x)


def read(run):
    with open(os.path.join(run, "analysis", "summary.json")) as f:
        a = json.load(f)
    with open(os.path.join(run, "sample", "sample.json")) as f:
        sample = json.load(f)
    ac, sd = a["anticrack"], a["stress_drops"]
    events = sd.get("events", [])
    return {
        "run": os.path.basename(os.path.normpath(run)), "dir": run,
        "phi": sample["packing_fraction"], "z": sample["mean_bonds_per_particle"],
        "target_phi": target_phi(run, sample["packing_fraction"]),
        "e0": initial_modulus(run), "peak": num(a["peak_stress_mpa"]), "eps_p": num(a["peak_strain"]),
        "early": num(a.get("early_drop")), "drop": num(a["post_peak_drop"]),
        "drops": sd["drops"], "bursts": sum(e["burst"] for e in events),
        "dips": sum(e["entropy_dip"] for e in events), "s_min": num(a["entropy_min"]),
        "breaks": a["n_breaks"], "ac": ac, "dphi": num(a["dilatancy"].get("median_change")),
        "mode": a["failure_mode"], "end": num(a["final_strain_reached"]),
    }


def layer_text(ac):
    if not ac["evaluated"]:
        return "not evaluated"
    lo, hi = ac["z0_over_h"]
    return (f"{lo:.2f}-{hi:.2f} ({ac['width']:.0f} D), x{ac['contrast']:.2f}, "
            f"{ac['significance']:.1f} sd, jump {ac['jump_share_of_shortening']:.3f}")


def window_text(ac):
    if not ac["evaluated"] or ac.get("onset_strain") is None:
        return "-"
    span = ac.get("span_strain")
    return f"{ac['onset_strain']:.3f}-" + (f"{span:.3f}" if span is not None else "never")


def table(rows):
    out = ["| run | phi | Z | E, 0.001-0.008 (MPa) | sigma_p (MPa) | eps_p | fall within eps_p | "
           "fall by the end | stress drops (bursts, entropy dips) | S_min | breaks | most damaged "
           "layer: z0/H, width, contrast, sigma, jump share | onset-span | median phi_l change | "
           "mode |",
           "|" + "---|" * 15]
    for r in rows:
        out.append(
            f"| {r['run']} | {r['phi']:.3f} | {r['z']:.3f} | {r['e0']:.4g} | {r['peak']:.4g} | "
            f"{r['eps_p']:.3f} | {r['early']:.2f} | {r['drop']:.2f} | {r['drops']} ({r['bursts']}, "
            f"{r['dips']}) | {r['s_min']:.3f} | {r['breaks']} | {layer_text(r['ac'])} | "
            f"{window_text(r['ac'])} | {r['dphi']:+.4f} | {r['mode']} |")
    return "\n".join(out)


def power_law(x, y):
    """Exponent and prefactor of y = a x^b by least squares in logs."""
    b, ln_a = np.polyfit(np.log(x), np.log(y), 1)
    return b, np.exp(ln_a)


def by_phi(rows, resamples=2000, seed=1):
    groups = defaultdict(list)
    for r in rows:
        groups[r["target_phi"]].append(r)
    out = ["| phi | runs | modes | Z phi | E (MPa) | sigma_p (MPa) | eps_p | median phi_l change |",
           "|---|---|---|---|---|---|---|---|"]
    for phi in sorted(groups):
        g = groups[phi]
        modes = defaultdict(int)
        for r in g:
            modes[r["mode"]] += 1
        zphi = np.array([r["z"] * r["phi"] for r in g])
        stat = lambda k: (np.mean([r[k] for r in g]), np.std([r[k] for r in g], ddof=1) if len(g) > 1 else 0.0)
        e, s, ep, dp = stat("e0"), stat("peak"), stat("eps_p"), stat("dphi")
        out.append(f"| {phi:.3f} | {len(g)} | {', '.join(f'{m} {n}' for m, n in sorted(modes.items()))} | "
                   f"{zphi.mean():.3f} | {e[0]:.4g} +- {e[1]:.2g} | {s[0]:.4g} +- {s[1]:.2g} | "
                   f"{ep[0]:.3f} +- {ep[1]:.3f} | {dp[0]:+.4f} +- {dp[1]:.4f} |")
    rng = np.random.default_rng(seed)
    keys = sorted(groups)
    if len(keys) < 2:
        return "\n".join(out), groups
    for name, col in (("E", "e0"), ("sigma_p", "peak")):
        x = np.array([r["z"] * r["phi"] for r in rows])
        y = np.array([r[col] for r in rows])
        b, a = power_law(x, y)
        boot = []
        for _ in range(resamples):
            pick = [groups[k][rng.integers(len(groups[k]))] for k in keys]
            boot.append(power_law([r["z"] * r["phi"] for r in pick], [r[col] for r in pick])[0])
        out.append(f"\n{name} ~ (Z phi)^{b:.2f} (bootstrap over seeds: +- {np.std(boot):.2f}), "
                   f"prefactor {a:.4g} MPa, over {len(rows)} runs at {len(keys)} phi")
    return "\n".join(out), groups


def figures(rows, groups, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(out, exist_ok=True)
    colours = {"shear_band": "tab:red", "ductile": "tab:green", "compaction_band": "tab:blue",
               "undetermined": "0.5"}
    fig, ax = plt.subplots(figsize=(7, 4.5))
    cmap = plt.get_cmap("viridis")
    keys = sorted(groups)
    for n, phi in enumerate(keys):
        for k, r in enumerate(groups[phi]):
            s = np.genfromtxt(os.path.join(r["dir"], "series.csv"), delimiter=",", names=True)
            ax.plot(s["strain"], s["stress_mpa"], color=cmap(n / max(1, len(keys) - 1)), lw=0.8,
                    label=f"phi = {phi:.3f}" if k == 0 else None)
    ax.set_xlabel("strain")
    ax.set_ylabel("stress (MPa)")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "stress_strain.png"), dpi=150)
    plt.close(fig)

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for r in rows:
        c = colours.get(r["mode"], "k")
        axes[0].plot(r["phi"], r["dphi"], "o", color=c)
        axes[1].loglog(r["z"] * r["phi"], r["e0"], "o", color=c)
        axes[2].loglog(r["z"] * r["phi"], r["peak"], "o", color=c)
    for m, c in colours.items():
        axes[0].plot([], [], "o", color=c, label=m)
    axes[0].axhline(0, color="k", lw=0.5)
    axes[0].set_xlabel("phi")
    axes[0].set_ylabel("change of the median local phi")
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("Z phi")
    axes[1].set_ylabel("E, strain 0.001-0.008 (MPa)")
    axes[2].set_xlabel("Z phi")
    axes[2].set_ylabel("sigma_p (MPa)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "modes.png"), dpi=150)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--by-phi", action="store_true")
    ap.add_argument("--figures")
    a = ap.parse_args()
    rows = [read(r) for r in a.runs if os.path.exists(os.path.join(r, "analysis", "summary.json"))]
    rows.sort(key=lambda r: (r["phi"], r["run"]))
    print(table(rows))
    if a.by_phi or a.figures:
        text, groups = by_phi(rows)
        if a.by_phi:
            print()
            print(text)
        if a.figures:
            figures(rows, groups, a.figures)


if __name__ == "__main__":
    main()
