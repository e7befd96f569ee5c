"""What every validation check shares: the runs of the validation's grids (every seed of a point
averaged, as in points.py), the Check record and its verdicts, and the gamma_0,m estimates."""
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .. import formatting, minimum_viscosity
from ..points import by_curve, collect
from .sources import GRIDS


PASS, FAIL, UNDECIDED = "PASS", "FAIL", "UNDECIDED"


@dataclass
class Check:
    key: str
    group: str            # "paper" or "literature"
    claim: str
    source: str
    measured: str
    tolerance: str
    verdict: str
    decide: str = ""      # what would decide an UNDECIDED check
    figure: object = ""   # a figure's name, or a tuple of names
    rows: list = field(default_factory=list)   # detail lines


def load(con, grid):
    """Rows of every run of the validation's grids (done or not), with their results."""
    names = GRIDS[grid]
    marks = ",".join("?" * len(names))
    sql = f"""
      SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed, r.status,
             r.particles, r.strain AS run_strain, x.*
      FROM runs r LEFT JOIN results x USING (run_key)
      WHERE r.run_key IN (SELECT sr.run_key FROM sweep_runs sr JOIN sweeps s USING (sweep_id)
                          WHERE s.grid_name IN ({marks}))
      ORDER BY r.protocol, r.phi, r.mu, r.gamma0, r.seed"""
    rows = [dict(r) for r in con.execute(sql, names)]
    for r in rows:
        if r["status"] != "done":
            for k in list(r):
                if k not in ("run_key", "protocol", "phi", "mu", "gamma0", "theta0", "seed",
                             "status", "particles", "run_strain"):
                    r[k] = None
    add_coarse_errors(con, rows)
    keys = {r["run_key"] for r in rows}
    gofr = [dict(r) for r in con.execute(
        "SELECT run_key, h_lo, h_hi, theta_lo, theta_hi, g FROM gofr")] if keys else []
    gofr = [g for g in gofr if g["run_key"] in keys]
    has_res = con.execute("SELECT count(*) FROM sqlite_master WHERE name = 'validation_resistance'"
                          ).fetchone()[0]
    res = [dict(r) for r in con.execute("SELECT * FROM validation_resistance")] if has_res else []
    return rows, gofr, res


# The per-cycle series (cycles table) of each quantity that has one, by results column.
CYCLE_SERIES = ("eta_star", "eta_star_contact", "N1", "N1_contact", "N2", "Z")
# Fewer measured cycles than the engine's min_run_cycles: not even a coarse error.
MIN_RUN_CYCLES = 20
QUARTERS = 4


def coarse_error(values):
    """Half the range of the means of the four quarters of a run's measured cycles; None for
    fewer than MIN_RUN_CYCLES values. For independent quarters it is about twice the standard
    error of the mean (the expected range of four normal values is 2.06 of their deviation, and
    the mean's error is half of it); for a drifting series it spans the drift."""
    values = np.asarray(values, dtype=float)
    if len(values) < MIN_RUN_CYCLES or not np.isfinite(values).all():
        return None
    means = [q.mean() for q in np.array_split(values, QUARTERS)]
    return (max(means) - min(means)) / 2


def add_coarse_errors(con, rows):
    """Gives each done run whose stored error of a CYCLE_SERIES quantity is unknown (fewer than 8
    batches of its correlated cycles, docs/statistics.md) the coarse error of its per-cycle series
    after the transient, flagged `<err column>_coarse`."""
    for r in rows:
        if r["status"] != "done":
            continue
        missing = [c for c in CYCLE_SERIES if r.get(c) is not None and r.get(c + "_err") is None]
        if not missing:
            continue
        cols = ", ".join(missing)
        kept = con.execute(f"SELECT {cols} FROM cycles WHERE run_key = ? AND cycle >= ? ORDER BY cycle",
                           (r["run_key"], r.get("transient_cycles") or 0)).fetchall()
        for i, c in enumerate(missing):
            e = coarse_error([row[i] for row in kept]) if all(row[i] is not None for row in kept) else None
            if e is not None:
                r[c + "_err"] = e
                r[c + "_err_coarse"] = True


class Data:
    def __init__(self, rows, gofr, res):
        self.rows, self.gofr, self.res = rows, gofr, res
        self.eta = collect(rows, "eta_star", "eta_star_err")
        self.eta_c = collect(rows, "eta_star_contact", "eta_star_contact_err")
        self.n1 = collect(rows, "N1", "N1_err")
        self.n1_c = collect(rows, "N1_contact", "N1_contact_err")
        self.n2 = collect(rows, "N2", "N2_err")
        self.z = collect(rows, "Z", "Z_err")
        self.d = collect(rows, "D_eff", "D_eff_err")
        self.slope = collect(rows, "msd_slope")
        self.strain = {(r["protocol"], r["phi"], r["mu"], r["gamma0"]): r["run_strain"] for r in rows}
        self.particles = sorted({r["particles"] for r in rows})

    @staticmethod
    def curve(points, series, phi, mu):
        return by_curve(points).get((series, round(phi, 12), round(mu, 12)), [])

    @staticmethod
    def steady(points, phi, mu):
        c = by_curve(points).get(("ss", round(phi, 12), round(mu, 12)), [])
        return c[0] if c and c[0].has_value else None

    def curves(self, series):
        return {(phi, mu): c for (s, phi, mu), c in by_curve(self.eta).items() if s == series}


# OS's N1 and N2 are cycle means over eta0 gdot0 (the rate amplitude, engine/rheology.cpp),
# while |gdot| averages 2 gdot0 / pi over an OS cycle: a rate-independent (Stokes) response then
# gives 2/pi of the SS value. Against SS, OS's are compared times pi/2, per the mean rate.
# RS and RRS keep |gdot| = gdot0.
MEAN_RATE_FACTOR = {"os": math.pi / 2}


def per_mean_rate(p, series):
    """The point scaled by the cycle's mean |gdot| instead of its amplitude (MEAN_RATE_FACTOR)."""
    f = MEAN_RATE_FACTOR.get(series, 1.0)
    return p if f == 1.0 else dataclasses.replace(p, value=p.value * f, err=None if p.err is None else p.err * f)


def m(p):
    """Measured text of a point; a coarse error is marked so."""
    if p is None or not p.has_value:
        return "—" if p is None else f"— ({p.status})"
    return formatting.measured_text(p.value, p.err) + (" (coarse)" if p.coarse else "")


def known(*points):
    return all(p is not None and p.has_value and p.err is not None and math.isfinite(p.err)
               for p in points)


def gm_text(e):
    if e["gamma_0m"] is None:
        return f"not bracketed ({e['note']})"
    coarse = [n for n in e["note"].split("; ") if n.startswith("coarse error")]
    return (f"{e['gamma_0m']:.3g} [{e['low']:.3g}, {e['high']:.3g}]"
            + ("" if resolved(e) else " (interval from bin widths: η* errors unknown)")
            + "".join(f" ({n})" for n in coarse))


def gm_estimates(data, series):
    out = {}
    for (phi, mu), c in data.curves(series).items():
        out[(phi, mu)] = minimum_viscosity.estimate(c, np.random.default_rng(minimum_viscosity.SEED))
    return out


def resolved(e):
    """gamma_0,m with an interval from the errors (not from bin widths)."""
    return e["gamma_0m"] is not None and "within its errors" in e["method"]


def sigma_above(a, b):
    """(a - b) in units of the combined error; None when an error is unknown."""
    if not known(a, b):
        return None
    s = math.hypot(a.err, b.err)
    return math.inf if s == 0 else (a.value - b.value) / s


def combine(verdicts):
    if not verdicts:
        return UNDECIDED
    if FAIL in verdicts:
        return FAIL
    if UNDECIDED in verdicts:
        return UNDECIDED
    return PASS
