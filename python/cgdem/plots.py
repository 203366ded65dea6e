"""Figures of a run on matplotlib axes: plot_*(run, ax=None) returns the axes."""


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    return ax


def plot_stress_strain(run, ax=None, **style):
    """Stress (MPa) against strain, from series.csv."""
    ax = _axes(ax)
    s = run.series
    ax.plot(s["strain"], s["stress_mpa"], **style)
    ax.set_xlabel("strain")
    ax.set_ylabel("stress (MPa)")
    return ax


def plot_activity(run, ax=None, **style):
    """Microcrack activity (docs/model.md 7.2), from `cgdem analyze`'s activity table."""
    ax = _axes(ax)
    a = run.analysis_table("activity")
    ax.step(a["strain_lo"], a["breaks_per_strain"], where="post", **style)
    ax.set_xlabel("strain")
    ax.set_ylabel("breaks per unit strain")
    return ax


def plot_breaks(run, ax=None, **style):
    """The breaks in the x-z plane, coloured by the strain at breaking."""
    ax = _axes(ax)
    b = run.breaks
    if b.size:
        ax.scatter(b["x"], b["z"], c=b["strain"], s=6, **style)
    ax.set_xlabel("x (D)")
    ax.set_ylabel("z (D)")
    ax.set_aspect("equal")
    return ax
