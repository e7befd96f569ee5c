"""What a run costs and what its error is worth: the run_cost table and how the relative error
of eta* shrinks with wall time (batch means: rel_err ~ wall_seconds^-1/2 expected)."""
import math

import numpy as np

from . import formatting, protocols
from .tables import Column, Measured, Table

EXPECTED_EXPONENT = -0.5
MIN_POINTS_PER_RUN = 3


def cost_table(rows):
    t = Table("run_cost", "Cost of each run: wall time, strain, steps and relative error of η*",
              [Column("run_key", "run", "run", "text"),
               Column("protocol", "protocol", "protocol", "text"),
               Column("phi", "φ", r"$\phi$", "number"),
               Column("mu", "μc", r"$\mu_c$", "number"),
               Column("gamma0", "γ0", r"$\gamma_0$", "number"),
               Column("theta0", "θ0", r"$\theta_0$", "number"),
               Column("integrator", "integrator", "integrator", "text"),
               Column("status", "status", "status", "text"),
               Column("wall_seconds", "wall [s]", "wall [s]", "number"),
               Column("strain", "strain", "strain", "number"),
               Column("steps", "steps", "steps", "number"),
               Column("eta_star", "η*", r"$\eta_r^*$", "measured"),
               Column("rel_err", "rel. error of η*", r"rel.\ err.", "number")])
    for r in rows:
        t.rows.append([r["run_key"], r["protocol"], r["phi"], r["mu"], r["gamma0"], r["theta0"],
                       r["integrator"], r["status"], r["wall_seconds"], r["strain"], r["steps"],
                       Measured(r["eta_star"], r["eta_star_err"],
                                r["status"] if r["status"] != "done" else "no value"),
                       r["rel_err"]])
    unknown = sum(1 for r in rows if r["status"] == "done" and r["rel_err"] is None)
    if unknown:
        t.notes.append(f"{unknown} done run(s) with relative error unknown (NULL standard error).")
    return t


def _runs(rows):
    """{run_key: (series, log wall, log rel_err)} of the usable cycle rows."""
    runs = {}
    for r in rows:
        w, e = r["wall_seconds"], r["rel_err"]
        if w is None or e is None or w <= 0 or e <= 0:
            continue
        entry = runs.setdefault(r["run_key"], (r["protocol"], [], []))
        entry[1].append(math.log(w))
        entry[2].append(math.log(e))
    return {k: (p, np.array(x), np.array(y)) for k, (p, x, y) in runs.items()
            if len(x) >= MIN_POINTS_PER_RUN}


def fit_exponent(runs):
    """Common slope b of log rel_err = a_run + b log wall (one intercept per run), its
    standard error, and the point count: runs differ in cost per cycle, not in how the
    error decays."""
    sxx = sxy = 0.0
    n = 0
    for _, x, y in runs.values():
        dx, dy = x - x.mean(), y - y.mean()
        sxx += float(dx @ dx)
        sxy += float(dx @ dy)
        n += len(x)
    if sxx <= 0:
        return None, None, n
    b = sxy / sxx
    rss = sum(float(((y - y.mean()) - b * (x - x.mean())) @ ((y - y.mean()) - b * (x - x.mean())))
              for _, x, y in runs.values())
    dof = n - len(runs) - 1
    se = math.sqrt(rss / dof / sxx) if dof > 0 else None
    return b, se, n


def exponent_table(rows):
    """The fitted exponent over all runs and per protocol (from error_vs_walltime)."""
    runs = _runs(rows)
    t = Table("error_vs_walltime_fit",
              "How the relative error of η* shrinks with wall time: rel_err ∝ wall_seconds^b",
              [Column("scope", "runs fitted", "runs fitted", "text"),
               Column("runs", "runs", "runs", "number"),
               Column("points", "cycles", "cycles", "number"),
               Column("exponent", "b", r"$b$", "measured"),
               Column("expected", "expected b", "expected", "number")])
    scopes = [("all protocols", None)] + [
        (protocols.NAMES.get(p, p), p)
        for p in sorted({p for p, _, _ in runs.values()}, key=protocols.sort_key)]
    for label, protocol in scopes:
        subset = {k: v for k, v in runs.items() if protocol is None or v[0] == protocol}
        b, se, n = fit_exponent(subset)
        t.rows.append([label, len(subset), n, Measured(b, se, "too few points"),
                       EXPECTED_EXPONENT])
    t.notes.append("One slope shared by all runs of a scope, one intercept per run (runs differ "
                   "in cost per cycle); cycles with an unknown running error are left out. "
                   "b = -1/2 is the batch-means expectation for uncorrelated cycles.")
    if not runs:
        t.notes.append("No run has three or more cycles with a known running error.")
    return t


def exponent_summary(table):
    """One sentence for the index, from the 'all protocols' row."""
    if not table.rows:
        return "no cycles recorded"
    b = table.rows[0][3]
    if b.value is None:
        return "not enough cycles with a known running error to fit"
    return (f"rel_err ∝ t^b with b = {formatting.measured_text(b.value, b.err)} over "
            f"{table.rows[0][1]} runs (−1/2 expected)")
