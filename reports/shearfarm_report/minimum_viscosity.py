"""The minimum-viscosity amplitude gamma_0,m of each (protocol, phi, mu) curve (paper Sec. 3.1).

gamma_0,m is the vertex of the parabola through the lowest measured eta* and its two
neighbours, in log gamma0 (the grid is logarithmic). Its 68% interval comes from resampling
every eta* within its standard error (Gaussian, fixed seed), widened by a quarter of the grid
step either side: the curve is not a parabola across two bins, and that error of the vertex
does not shrink with the errors of eta*. When an error is unknown, the interval is the
half-width of the bracketing bins instead. A minimum at the edge of the grid is not
bracketed: gamma_0,m is then left empty, not extrapolated.
"""

import numpy as np

from . import formatting
from .points import by_curve
from .tables import Column, Measured, Table

RESAMPLES = 4000
SEED = 12345


def _vertex(x, y):
    """x of the vertex of the parabola through three points (x sorted, y[1] lowest)."""
    d0, d2 = x[1] - x[0], x[1] - x[2]
    num = d0 ** 2 * (y[1] - y[2]) - d2 ** 2 * (y[1] - y[0])
    den = d0 * (y[1] - y[2]) - d2 * (y[1] - y[0])
    return x[1] if den == 0 else x[1] - 0.5 * num / den


def _vertices(x, ys):
    """Vertex per row of ys (samples x points) whose minimum is interior; NaN otherwise."""
    i = np.argmin(ys, axis=1)
    out = np.full(len(ys), np.nan)
    for k in np.nonzero((i > 0) & (i < len(x) - 1))[0]:
        j = i[k]
        out[k] = _vertex(x[j - 1:j + 2], ys[k, j - 1:j + 2])
    return out


def estimate(curve, rng=None):
    """dict(gamma_0m, low, high, grid_min point, method, note) for a curve of grid points."""
    pts = [p for p in curve if p.gamma0 is not None and p.gamma0 > 0 and p.has_value]
    if len(pts) < 3:
        return dict(gamma_0m=None, low=None, high=None, at=min(pts, key=lambda p: p.value)
                    if pts else None, method="", note=f"only {len(pts)} amplitude(s) with a value")
    x = np.log10([p.gamma0 for p in pts])
    y = np.array([p.value for p in pts])
    j = int(np.argmin(y))
    at = pts[j]
    if j == 0 or j == len(pts) - 1:
        return dict(gamma_0m=None, low=None, high=None, at=at, method="",
                    note=f"lowest η* at the grid edge γ0 = {formatting.parameter(at.gamma0)}: "
                         "minimum not bracketed")
    xv = _vertex(x[j - 1:j + 2], y[j - 1:j + 2])
    gap_inside = any(p.gamma0 is not None and pts[j - 1].gamma0 < p.gamma0 < pts[j + 1].gamma0
                     and not p.has_value for p in curve)
    note = "a failed or unfinished run lies inside the bracket" if gap_inside else ""
    errs = np.array([np.nan if p.err is None else p.err for p in pts])
    if np.isfinite(errs[j - 1:j + 2]).all():
        # Points of unknown error elsewhere on the curve are held at their value.
        rng = rng or np.random.default_rng(SEED)
        ys = y + np.nan_to_num(errs) * rng.standard_normal((RESAMPLES, len(y)))
        xs = _vertices(x, ys)
        inside = np.isfinite(xs)
        share = inside.mean()
        lo, hi = np.percentile(xs[inside], [16, 84]) if inside.any() else (xv, xv)
        step = (x[j + 1] - x[j - 1]) / 8   # a quarter of the mean grid step around the minimum
        lo, hi = min(lo, xv) - step, max(hi, xv) + step
        method = ("parabola in log γ0; 68% interval from resampling η* within its errors, "
                  "± a quarter grid step for the parabola's own error")
        coarse = [formatting.parameter(p.gamma0) for p in pts[j - 1:j + 2] if p.coarse]
        if coarse:
            note = "; ".join(filter(None, [note, "coarse error at γ0 = " + ", ".join(coarse)]))
        held = [formatting.parameter(p.gamma0) for p, e in zip(pts, errs) if not np.isfinite(e)]
        if held:
            note = "; ".join(filter(None, [note, "error unknown at γ0 = " + ", ".join(held)
                                           + " (held fixed)"]))
        if share < 0.95:
            note = "; ".join(filter(None, [note, f"{100 * (1 - share):.0f}% of resamples put the "
                                                 "minimum at the grid edge"]))
    else:
        half = (x[j + 1] - x[j - 1]) / 4
        lo, hi = xv - half, xv + half
        method = ("parabola in log γ0; interval: half-width of the bracketing bins "
                  "(η* error unknown in the bracket)")
    return dict(gamma_0m=10 ** xv, low=10 ** min(lo, xv), high=10 ** max(hi, xv), at=at,
                method=method, note=note)


def table(points):
    """The gamma_0,m table from the eta* points of every periodic protocol."""
    t = Table("minimum_viscosity_amplitude",
              "Minimum-viscosity amplitude γ0,m per protocol, φ and μc",
              [Column("protocol", "protocol", "protocol", "text"),
               Column("phi", "φ", r"$\phi$", "text"),
               Column("mu", "μc", r"$\mu_c$", "text"),
               Column("gamma_0m", "γ0,m", r"$\gamma_{0,m}$", "number"),
               Column("gamma_0m_low", "γ0,m low (16%)", r"low", "number"),
               Column("gamma_0m_high", "γ0,m high (84%)", r"high", "number"),
               Column("gamma0_at_min", "γ0 of lowest η*", r"$\gamma_0$ of min", "number"),
               Column("eta_star_min", "lowest η*", r"$\eta^*_{r,\min}$", "measured"),
               Column("method", "method / note", "method", "text")])
    rng = np.random.default_rng(SEED)
    for (series, phi, mu), curve in by_curve(points).items():
        if series == "ss":
            continue
        e = estimate(curve, rng)
        at = e["at"]
        t.rows.append([curve[0].series_name, formatting.phi(phi), formatting.parameter(mu),
                       e["gamma_0m"], e["low"], e["high"],
                       at.gamma0 if at else None,
                       Measured(at.value, at.err) if at else Measured(None),
                       "; ".join(filter(None, [e["method"], e["note"]])) or "—"])
    t.notes.append("Empty γ0,m: the minimum is not bracketed by the grid (no extrapolation).")
    return t
