"""Pair distribution g(h, theta) maps (paper Fig. f:g_rad_ang_OS_RS): polar maps with the angle
in the shear plane and the gap h as radius, the contact h = 0 marked red; one map per run that
recorded g (OS/RS rows, amplitudes across)."""
import math

import numpy as np

from .. import formatting, protocols
from . import style
from .common import Drawing

NAME = QUERY = "pair_distribution"
TITLE = "Pair distribution g(h, θ) in the shear plane"
PAPER = "Fig. 10 (f:g_rad_ang_OS_RS)"
MAX_COLUMNS = 4


def _map(rows):
    """(theta edges, h edges, g[h, theta]) of one run; NaN where a bin is absent."""
    h_edges = sorted({r["h_lo"] for r in rows} | {r["h_hi"] for r in rows})
    t_edges = sorted({r["theta_lo"] for r in rows} | {r["theta_hi"] for r in rows})
    hi = {v: i for i, v in enumerate(h_edges)}
    ti = {v: i for i, v in enumerate(t_edges)}
    g = np.full((len(h_edges) - 1, len(t_edges) - 1), np.nan)
    for r in rows:
        i, j = hi[r["h_lo"]], ti[r["theta_lo"]]
        if i < g.shape[0] and j < g.shape[1]:
            g[i, j] = r["g"]
    return np.array(t_edges), np.array(h_edges), g


def draw(rows):
    if not rows:
        return Drawing(reason="no g(h, θ) recorded (gofr table empty for done runs)")
    runs = {}
    for r in rows:
        runs.setdefault((r["phi"], r["mu"], protocols.series_key(r["protocol"], r["theta0"]),
                         r["gamma0"] if r["gamma0"] is not None else -1.0, r["seed"]),
                        []).append(r)
    keys = sorted(runs, key=lambda k: (k[0], k[1], protocols.sort_key(k[2]), k[3], k[4]))
    ncols = min(MAX_COLUMNS, len(keys))
    nrows = math.ceil(len(keys) / ncols)
    fig, axes = style.panel_grid(nrows, ncols, 3.3, 3.2, subplot_kw={"projection": "polar"},
                                 gridspec_kw={"wspace": 0.45, "hspace": 0.45})
    maps = [_map(runs[k]) for k in keys]
    # Robust colour scale: a few sparsely sampled bins must not wash out the whole map.
    values = np.concatenate([g[np.isfinite(g)] for _, _, g in maps])
    vmax = float(np.percentile(values, 99.5)) if values.size else 1.0
    vmax = vmax if vmax > 0 else 1.0
    h_min = min(h[0] for _, h, _ in maps)
    mesh = None
    h_max = max(h[-1] for _, h, _ in maps)
    # The polar radius must be >= 0, and the near-contact bins matter most: the smallest gap
    # binned sits on an inner ring (not at the centre), so contacts read as a band, not a dot.
    hole = 0.3 * (h_max - h_min)
    for ax, key, (t, h, g) in zip(axes.flat, keys, maps):
        phi, mu, series, gamma0, _ = key
        r = h - h_min + hole
        mesh = ax.pcolormesh(t, r, g, cmap="magma", vmin=0.0, vmax=vmax, shading="flat")
        if h[0] <= 0.0 <= h[-1]:
            ax.plot(np.linspace(0, 2 * math.pi, 200), np.full(200, hole - h_min), color="red",
                    linewidth=1.2)
        ax.set_ylim(0, h_max - h_min + hole)
        ticks = [hole - h_min if h_min < 0 else hole, h_max - h_min + hole]
        ax.set_yticks(ticks)
        ax.set_yticklabels([f"h={round(v - hole + h_min, 9):g}" for v in ticks], fontsize=6)
        ax.set_rlabel_position(60)
        ax.grid(alpha=0.3)
        ax.set_xticks(np.radians([0, 90, 180, 270]))
        ax.set_xticklabels(["0°", "90°", "180°", "270°"], fontsize=7)
        amp = "" if gamma0 < 0 else rf", $\gamma_0 = {formatting.parameter(gamma0)}$"
        ax.set_title(f"{protocols.NAMES.get(series, series)}{amp}\n"
                     rf"$\phi = {formatting.phi(phi)}$, $\mu_c = {formatting.parameter(mu)}$",
                     fontsize=8, pad=10)
    for ax in list(axes.flat)[len(keys):]:
        ax.set_visible(False)
    fig.colorbar(mesh, ax=axes.ravel().tolist(), shrink=0.8, label=r"$g(h, \theta)$",
                 extend="max" if any(np.nanmax(g) > vmax for _, _, g in maps) else "neither")
    return Drawing(fig, ["Radius: gap h/a1, from the smallest gap binned (inner ring) outwards; "
                         "red circle: contact h = 0; θ from the flow direction (90° = gradient)."])
