"""Grid points of a sweep: one value (with its error) per protocol, phi, mu and gamma0.

A query lists every run of the grid, done or not; runs that differ only in the seed are one
grid point, whose value is the mean over the done seeds and whose standard error is
sqrt(sum err_i^2) / n (unknown if any seed's error is unknown). A point with no done run keeps
the state of its runs, so tables and figures show it as a gap with a reason.
"""
import math
from dataclasses import dataclass

from . import protocols

# A point's state when no run of it is done, most telling first.
NOT_DONE_PRIORITY = ("failed", "running", "pending")


@dataclass(frozen=True)
class Point:
    series: str            # protocols.series_key: 'ss', 'os', 'rs', 'rrs', 'rrs_theta0_2pi'
    series_name: str
    phi: float
    mu: float
    gamma0: float | None   # None for steady shear
    value: float | None
    err: float | None      # None: error unknown (or the quantity has no error column)
    status: str            # 'done' or the state of its runs: 'failed', 'running', 'pending'
    seeds: int             # done runs averaged
    coarse: bool = False   # err is the validation's coarse error of a run whose stored error is unknown

    @property
    def has_value(self):
        return self.value is not None and math.isfinite(self.value)


def _key(value):
    # REAL parameters come back exactly as stored; rounding only merges float noise.
    return None if value is None else round(float(value), 12)


def collect(rows, column, err_column=None):
    """Points of one quantity from query rows (which carry protocol, theta0, phi, mu, gamma0,
    status), in the paper's order: series, phi, mu, gamma0."""
    groups = {}
    for row in rows:
        series = protocols.series_key(row["protocol"], row.get("theta0"))
        key = (series, _key(row["phi"]), _key(row["mu"]),
               None if row["protocol"] == "ss" else _key(row["gamma0"]))
        groups.setdefault(key, {"name": protocols.series_name(row["protocol"], row.get("theta0")),
                                "rows": []})["rows"].append(row)
    points = []
    for (series, phi, mu, gamma0), group in groups.items():
        done = [r for r in group["rows"] if r.get("status", "done") == "done"]
        with_value = [r for r in done if r.get(column) is not None]
        if with_value:
            n = len(with_value)
            value = sum(float(r[column]) for r in with_value) / n
            err = None
            if err_column and all(r.get(err_column) is not None for r in with_value):
                err = math.sqrt(sum(float(r[err_column]) ** 2 for r in with_value)) / n
            coarse = bool(err_column) and any(r.get(err_column + "_coarse") for r in with_value)
            status = "done"
        else:
            value, err, n, coarse = None, None, 0, False
            states = {r.get("status") for r in group["rows"]}
            status = next((s for s in NOT_DONE_PRIORITY if s in states), "done")
        points.append(Point(series, group["name"], phi, mu, gamma0, value, err, status, n, coarse))
    points.sort(key=lambda p: (protocols.sort_key(p.series), p.phi, p.mu,
                               -1.0 if p.gamma0 is None else p.gamma0))
    return points


def series_of(points):
    """Series keys present, in the paper's order."""
    return sorted({p.series for p in points}, key=protocols.sort_key)


def by_curve(points):
    """{(series, phi, mu): [points sorted by gamma0]}: one curve of a figure."""
    curves = {}
    for p in points:
        curves.setdefault((p.series, p.phi, p.mu), []).append(p)
    return curves
