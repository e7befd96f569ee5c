"""MSD against accumulated strain for selected amplitudes (paper Figs. f:MSD and
f:dynamics_rrs a), log-log with slope-1 guides, one panel per protocol, at the phi and mu the
query selects (the paper's phi = 0.55, mu_c = 0.5 when swept)."""
import math

import matplotlib.pyplot as plt
import numpy as np

from .. import formatting, protocols
from . import style
from .common import Drawing

NAME = QUERY = "msd"
TITLE = "Mean square displacement against accumulated strain γ_t for selected γ0"
PAPER = "Fig. 7 (f:MSD) and Fig. 12a (f:dynamics_rrs)"
MAX_AMPLITUDES = 7


def select_amplitudes(gamma0s):
    """At most MAX_AMPLITUDES amplitudes spread evenly over the swept ones."""
    g = sorted(gamma0s)
    if len(g) <= MAX_AMPLITUDES:
        return g
    idx = np.unique(np.round(np.linspace(0, len(g) - 1, MAX_AMPLITUDES)).astype(int))
    return [g[i] for i in idx]


def slope_one_guides(ax, curves):
    """Black lines of slope 1 through the end of the lowest and the highest curve."""
    ends = sorted((y[-1], x[-1]) for x, y in curves if len(x))
    if not ends:
        return
    x_all = np.concatenate([x for x, _ in curves])
    xs = np.array([x_all.min(), x_all.max()])
    for k, (y_end, x_end) in enumerate({ends[0], ends[-1]}):
        ax.plot(xs, y_end / x_end * xs * 2.0, color="black", linewidth=0.8,
                linestyle=(0, (4, 2)), label="slope 1" if k == 0 else None)


def draw(rows):
    rows = [r for r in rows if r["strain"] and r["strain"] > 0 and r["msd"] and r["msd"] > 0]
    if not rows:
        return Drawing(reason="no MSD rows for OS, RS or RRS runs in the database")
    runs = {}
    for r in rows:
        key = (protocols.series_key(r["protocol"], r["theta0"]), r["gamma0"], r["seed"])
        runs.setdefault(key, {"name": protocols.series_name(r["protocol"], r["theta0"]),
                              "x": [], "y": []})
        runs[key]["x"].append(r["strain"])
        runs[key]["y"].append(r["msd"])
    series = sorted({k[0] for k in runs}, key=protocols.sort_key)
    fig, axes = style.panel_grid(1, len(series), 3.8, 3.3)
    all_g = sorted({k[1] for k in runs})
    norm = plt.matplotlib.colors.LogNorm(min(all_g), max(all_g)) if len(all_g) > 1 else None
    cmap = plt.get_cmap("viridis")
    for ax, s in zip(axes[0], series):
        chosen = select_amplitudes({k[1] for k in runs if k[0] == s})
        curves = []
        for (ks, g, seed), run in sorted(runs.items(), key=lambda kv: (kv[0][1], kv[0][2])):
            if ks != s or g not in chosen:
                continue
            x, y = np.array(run["x"]), np.array(run["y"])
            colour = cmap(norm(g) * 0.9) if norm else "tab:blue"
            ax.plot(x, y, marker="o", markersize=2.5, linewidth=1.1, color=colour,
                    label=rf"$\gamma_0 = {formatting.parameter(g)}$")
            curves.append((x, y))
        slope_one_guides(ax, curves)
        ax.set_xscale("log")
        ax.set_yscale("log")
        style.plain_log_ticks(ax, "x")
        ax.set_xlabel(style.STRAIN)
        ax.set_title(runs[next(k for k in runs if k[0] == s)]["name"])
        ax.grid(True, which="major", alpha=0.25, linewidth=0.6)
        ax.legend(loc="upper left", fontsize=7)
    axes[0][0].set_ylabel(style.MSD)
    phi, mu = rows[0]["phi"], rows[0]["mu"]
    fig.suptitle(rf"{style.phi_title(phi)}, {style.mu_label(mu)}")
    fig.tight_layout()
    notes = [f"At φ = {formatting.phi(phi)}, μc = {formatting.parameter(mu)} "
             "(the paper's choice when swept, else the densest φ, then largest μc, with MSD rows)."]
    present = set(series)
    notes += [f"No {protocols.NAMES[p]} MSD recorded." for p in ("os", "rs") if p not in present]
    if not (math.isclose(phi, 0.55) and math.isclose(mu, 0.5)):
        notes.append("The paper's MSD figure is at φ = 0.55, μc = 0.5, which has no MSD here.")
    return Drawing(fig, notes)
