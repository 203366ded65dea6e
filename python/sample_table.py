#!/usr/bin/python3
"""Packs the default cylinder at the published packing fractions and seeds and
compares N and Z with the publication's table of initial configurations
(docs/validation.md). Packing only, no run: about 2 s per sample.

    /usr/bin/python3 python/sample_table.py [--seeds 1,2,3] [--cgdem build/cgdem]
        [--work DIR] [-- --set KEY=VALUE ...]

Prints a Markdown table: N and Z (mean and standard deviation over the seeds),
their deviations from the published means, the fraction of the bonds in
contact (rest gap < 1e-3 D) and the median rest gap.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import numpy as np

# The publication's table: default cylinder (2R = 4.22 mm, H = 5.91 mm), bond
# cutoff 0.1 D, means over five realisations.
PUBLISHED = {
    0.350: (6754, 3.887), 0.375: (7207, 4.040), 0.400: (7721, 4.242),
    0.425: (8194, 4.535), 0.450: (8708, 4.841), 0.475: (9189, 5.218),
    0.500: (9665, 5.721), 0.525: (10136, 6.261), 0.550: (10616, 7.018),
    0.575: (11084, 7.837), 0.580: (11188, 7.979),
}


def pack(cgdem, work, phi, seed, extra):
    out = os.path.join(work, f"phi{phi:.3f}_seed{seed}")
    cmd = [cgdem, "pack", "--set", f"sample.phi={phi}", "--set", f"sample.seed={seed}",
           "--out", out, *extra]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "sample.json")) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--cgdem", default=os.path.join(os.path.dirname(__file__), "..", "build", "cgdem"))
    ap.add_argument("--work", default=None, help="keep the samples here (default: a temporary directory)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("extra", nargs="*", help="passed to cgdem pack (after --)")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    work = a.work or tempfile.mkdtemp(prefix="cgdem_table_")
    cases = [(phi, s) for phi in PUBLISHED for s in seeds]
    with ThreadPoolExecutor(a.jobs) as ex:
        res = list(ex.map(lambda c: pack(a.cgdem, work, c[0], c[1], a.extra), cases))
    print(f"| phi | N published | N cgdem | dN | Z published | Z cgdem | dZ | bonds in contact | median rest gap (D) |")
    print("|---|---|---|---|---|---|---|---|---|")
    worst_n = worst_z = 0.0
    within = 0
    for phi, (n_pub, z_pub) in PUBLISHED.items():
        r = [m for (p, _), m in zip(cases, res) if p == phi]
        n = np.array([m["n_particles"] for m in r], float)
        z = np.array([m["mean_bonds_per_particle"] for m in r])
        c = np.mean([m.get("bonds_in_contact_fraction", np.nan) for m in r])
        g = np.mean([m.get("median_rest_gap", np.nan) for m in r])
        dn = n.mean() / n_pub - 1
        dz = z.mean() / z_pub - 1
        worst_n = max(worst_n, abs(dn))
        worst_z = max(worst_z, abs(dz))
        within += abs(dz) <= 0.05 and abs(dn) <= 0.02
        sd = lambda v: v.std(ddof=1) if len(v) > 1 else 0.0
        print(f"| {phi:.3f} | {n_pub} | {n.mean():.0f} +- {sd(n):.0f} | {100 * dn:+.1f} % | {z_pub:.3f} | "
              f"{z.mean():.3f} +- {sd(z):.3f} | {100 * dz:+.1f} % | {100 * c:.1f} % | {g:.4f} |")
    print(f"\n{len(seeds)} seed(s) per phi; largest |dN| {100 * worst_n:.1f} %, largest |dZ| {100 * worst_z:.1f} %; "
          f"{within} of {len(PUBLISHED)} phi within 2 % (N) and 5 % (Z)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
