"""One quantity against gamma0 (rows) for every (phi, mu) (columns), one table per protocol,
with the steady-shear value as the reference row (the large-gamma0 limit, paper Sec. 3.1)."""
from . import formatting, protocols
from .points import collect, series_of
from .tables import Column, Measured, Table

GAP_TEXT = {"failed": "failed", "running": "running", "pending": "pending"}
SS_ROW = "SS (reference)"


def column_key(phi, mu):
    return f"phi={formatting.phi(phi)} mu={formatting.parameter(mu)}"


def _cell(point):
    if point is None:
        return Measured(None, None, "—")
    if point.has_value:
        return Measured(point.value, point.err)
    return Measured(None, None, GAP_TEXT.get(point.status, "no value"))


def build(rows, quantity):
    """Tables of `quantity` from query rows: one per periodic protocol series present (or one
    for SS alone when only SS was swept)."""
    points = collect(rows, quantity.key, quantity.err)
    steady = {(p.phi, p.mu): p for p in points if p.series == "ss"}
    periodic = [s for s in series_of(points) if s != "ss"]
    tables = []
    for series in periodic or (["ss"] if steady else []):
        own = [p for p in points if p.series == series]
        name = own[0].series_name
        pairs = sorted({(p.phi, p.mu) for p in own})
        columns = [Column("gamma0", "γ0", r"$\gamma_0$", "text")]
        columns += [Column(column_key(phi, mu),
                           f"φ={formatting.phi(phi)}, μc={formatting.parameter(mu)}",
                           rf"$\phi={formatting.phi(phi)}$, $\mu_c={formatting.parameter(mu)}$",
                           "measured", quantity.err is not None)
                    for phi, mu in pairs]
        table = Table(f"{quantity.key}_{series}",
                      f"{quantity.name}: {quantity.meaning}, {name} "
                      f"({protocols.LONG_NAMES.get(series.split('_')[0], series)})",
                      columns)
        if steady:
            table.rows.append([SS_ROW] + [_cell(steady.get(pair)) for pair in pairs])
        else:
            table.notes.append("No steady-shear (SS) runs: the reference row is missing.")
        grid = {(p.gamma0, p.phi, p.mu): p for p in own if p.gamma0 is not None}
        for gamma0 in sorted({g for g, _, _ in grid}):
            table.rows.append([formatting.parameter(gamma0)] +
                              [_cell(grid.get((gamma0, phi, mu))) for phi, mu in pairs])
        gaps = [p for p in own + list(steady.values()) if not p.has_value]
        if gaps:
            table.notes.append(f"{len(gaps)} grid point(s) without a value "
                               "(failed, unfinished or NULL): shown by their state, not filled in.")
        if series != "ss":
            table.notes.append("“—”: no run at that grid point.")
        if any(p.seeds > 1 for p in points):
            table.notes.append("Points with several seeds: mean over seeds, standard error "
                               "sqrt(Σ err²)/n.")
        tables.append(table)
    return tables
