#!/usr/bin/python3
"""A tiny synthetic sweep database, for testing the report before the engine can fill one.

Applies the schema (schema/NNN_*.sql up to the version the report supports) and inserts rows shaped like the paper's results: a viscosity
minimum at an intermediate strain amplitude (closer to the SS value at large gamma0), contact
stress and Z that are small below the minimum in OS but not in RS, negative N1/N2 above it,
a reversible-irreversible transition in D_eff for OS/RRS near the Pine et al. amplitude, and
batch-means errors that shrink like 1/sqrt(wall time). Deterministic (fixed seed).

Usage: /usr/bin/python3 reports/tests/synthetic_sweep.py --db FILE
"""
import argparse
import hashlib
import json
import math
import pathlib
import random
import sqlite3
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "reports"))
# Built at the schema version the report reads, by the migrations up to it, as the sweep's
# migrator (sweep/database.cpp) would: schema/NNN_*.sql in order, user_version = NNN.
from shearfarm_report.database import SUPPORTED_SCHEMA_VERSION as SCHEMA_VERSION  # noqa: E402


def migrations():
    files = sorted((int(f.name.split("_", 1)[0]), f) for f in (ROOT / "schema").glob("[0-9]*_*.sql"))
    return [f for n, f in files if n <= SCHEMA_VERSION]

PHIS = (0.40, 0.55)
MUS = (0.0, 0.2, 0.5)
GAMMA0S = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0)
RRS_PHI, RRS_MUS = 0.55, (0.0, 0.5)     # the paper runs RRS at phi = 0.55 only
SHEAR_RATE = 1e-2                          # gdot = gamma0 omega
MEASURED_STRAIN = 300.0
MAX_CYCLES = 120                           # keeps the file small; strain is what it is then
TRANSIENT_CYCLES = 5
BATCH_MIN = 4                              # batch-means error needs at least this many cycles
# One run reports too few steady cycles to have an error: the report must say "error unknown".
FEW_CYCLES_RUN = ("os", 0.40, 0.2, 5.0)
GOFR_RUNS = {("os", 0.40, 0.0, 0.05), ("os", 0.40, 0.0, 2.0),
             ("rs", 0.40, 0.0, 0.05), ("rs", 0.40, 0.0, 2.0)}


def pine_critical_amplitude(phi):
    return 0.14 * phi ** -1.93


def steady_viscosity(phi, mu):
    # Maron-Pierce form with a jamming fraction lowered by friction.
    phi_jam = 0.64 - 0.1 * mu
    return (1.0 - phi / phi_jam) ** -2


def minimum_amplitude(protocol, phi, mu):
    # gamma_0,m decreases with phi and mu and is smaller in RS than in OS, the protocols
    # approaching each other as phi grows (paper Sec. 3.1): RS at half of OS at phi = 0.40, at
    # OS's at phi = 0.55.
    g = 0.9 * (phi / 0.40) ** -5 * (1.0 - 0.3 * mu)
    return g * (0.5 + 0.5 * (phi - 0.40) / 0.15 if protocol == "rs" else 1.0)


def smooth_step(x, x0, power=4):
    return 1.0 / (1.0 + (x0 / x) ** power)


def model(protocol, phi, mu, gamma0):
    """Cycle-averaged truth of one run: dict of quantity -> value."""
    eta_ss = steady_viscosity(phi, mu)
    if protocol == "ss":
        contact = 0.3 + 0.5 * mu
        Z = 5.5 * phi / 0.55 - 2.0 * mu
        return dict(eta_star=eta_ss, contact_fraction=contact, delta=0.0,
                    N1=-0.05 * eta_ss, N2=-0.3 * eta_ss, Z=Z, D_eff=0.025, slope=1.0)
    gm = minimum_amplitude(protocol, phi, mu)
    x = math.log(gamma0 / gm)
    eta_min = 0.45 * eta_ss
    eta_far = 0.7 * eta_ss if x < 0 else eta_ss
    eta = eta_min + (eta_far - eta_min) * (1.0 - math.exp(-x * x / 2.0))
    above = smooth_step(gamma0, gm)
    contact_ss = 0.3 + 0.5 * mu
    floor = 0.02 if protocol in ("os", "rrs") else 0.25
    contact = contact_ss * (floor + (1 - floor) * above)
    bump = 0.02 * eta_ss * (1 + 4 * mu) * math.exp(-x * x)   # slightly positive N1 near gamma_0,m
    # Stored over eta0 gdot0: in OS |gdot| averages 2 gdot0 / pi, so a Stokes response gives 2/pi
    # of the SS normal stresses (engine/rheology.cpp); RS and RRS keep |gdot| = gdot0.
    rate = 2 / math.pi if protocol == "os" else 1.0
    N1 = (-0.05 * eta_ss * above + bump) * rate
    N2 = -0.3 * eta_ss * above * rate
    Z_ss = 5.5 * phi / 0.55 - 2.0 * mu
    Z = Z_ss * (0.01 + 0.99 * above) if protocol in ("os", "rrs") else Z_ss * (0.3 + 0.7 * above)
    if protocol in ("os", "rrs"):
        gc = 0.8 * pine_critical_amplitude(phi) * (1.0 - 0.3 * mu)
        D = 1e-6 + 0.02 * gamma0 * smooth_step(gamma0, gc, 6)
        slope = 1.0 if gamma0 > gc else 1.4
    else:
        D = 2e-3 * gamma0 ** 0.5 + 0.02 * gamma0 * above
        slope = 1.0
    return dict(eta_star=eta, contact_fraction=contact, delta=0.08, N1=N1, N2=N2, Z=Z,
                D_eff=D, slope=slope)


def strain_per_cycle(protocol, gamma0, theta0):
    return {"ss": 1.0, "os": 4 * (gamma0 or 0), "rs": 2 * math.pi * (gamma0 or 0),
            "rrs": 2 * (theta0 or 0) * (gamma0 or 0)}[protocol]


def mean_and_error(values):
    n = len(values)
    mean = sum(values) / n
    if n < BATCH_MIN:
        return mean, None
    var = sum((v - mean) ** 2 for v in values) / (n - 1)
    return mean, math.sqrt(var / n)


class Run:
    def __init__(self, protocol, phi, mu, gamma0, theta0=None, seed=1):
        self.protocol, self.phi, self.mu, self.gamma0, self.theta0, self.seed = (
            protocol, phi, mu, gamma0, theta0, seed)
        self.params = dict(protocol=protocol, phi=phi, mu=mu, gamma0=gamma0, theta0=theta0,
                           seed=seed, particles=500)
        self.params_json = json.dumps(self.params, sort_keys=True)
        self.run_key = hashlib.sha1(self.params_json.encode()).hexdigest()[:16]

    def key(self):
        return (self.protocol, self.phi, self.mu, self.gamma0)


def grid():
    runs = [Run("ss", phi, mu, None) for phi in PHIS for mu in MUS]
    for protocol in ("os", "rs"):
        runs += [Run(protocol, phi, mu, g) for phi in PHIS for mu in MUS for g in GAMMA0S]
    runs += [Run("rrs", RRS_PHI, mu, g, theta0=math.pi) for mu in RRS_MUS for g in GAMMA0S]
    return runs


def simulate(run, rng):
    """Per-cycle records, cycle-averaged results, MSD and cost of one synthetic run."""
    truth = model(run.protocol, run.phi, run.mu, run.gamma0)
    spc = strain_per_cycle(run.protocol, run.gamma0, run.theta0)
    n_cycles = min(MAX_CYCLES, math.ceil(MEASURED_STRAIN / spc))
    if run.key() == FEW_CYCLES_RUN:
        n_cycles = TRANSIENT_CYCLES + BATCH_MIN - 1
    dt = 0.05
    seconds_per_strain = (1.0 / SHEAR_RATE / dt) * 500 * 2e-6 * (1 + 4 * run.phi)
    cycles, samples = [], {q: [] for q in ("eta_star", "eta_prime", "eta_dprime", "hydro",
                                           "contact", "eta_prime_hydro", "eta_prime_contact",
                                           "eta_dprime_hydro", "eta_dprime_contact",
                                           "N1", "N1_hydro", "N1_contact",
                                           "N2", "N2_hydro", "N2_contact", "Z")}
    wall = 0.0
    for c in range(n_cycles):
        wall += spc * seconds_per_strain * (1 + 0.05 * rng.random())
        eta = truth["eta_star"] * (1 + 0.08 * rng.gauss(0, 1))
        cf = min(0.95, max(0.0, truth["contact_fraction"] * (1 + 0.05 * rng.gauss(0, 1))))
        d = truth["delta"]
        rec = dict(eta_star=eta, eta_prime=eta * math.cos(d), eta_dprime=eta * math.sin(d),
                   hydro=eta * (1 - cf), contact=eta * cf,
                   N1=truth["N1"] + 0.02 * truth["eta_star"] * rng.gauss(0, 1),
                   N2=truth["N2"] + 0.02 * truth["eta_star"] * rng.gauss(0, 1),
                   Z=max(0.0, truth["Z"] * (1 + 0.05 * rng.gauss(0, 1))))
        for part, frac in (("hydro", 1 - cf), ("contact", cf)):
            rec["eta_prime_" + part] = rec["eta_prime"] * frac
            rec["eta_dprime_" + part] = rec["eta_dprime"] * frac
            rec["N1_" + part] = rec["N1"] * (0.2 if part == "hydro" else 0.8)
            rec["N2_" + part] = rec["N2"] * (0.2 if part == "hydro" else 0.8)
        steady = c >= TRANSIENT_CYCLES
        if steady:
            for q in samples:
                samples[q].append(rec[q])
        running = running_err = None
        if steady:
            running, running_err = mean_and_error(samples["eta_star"])
        cycles.append((run.run_key, c, spc * (c + 1), wall, rec["eta_prime"],
                       rec["eta_prime_hydro"], rec["eta_prime_contact"], rec["eta_dprime"],
                       rec["eta_dprime_hydro"], rec["eta_dprime_contact"], rec["eta_star"],
                       rec["hydro"], rec["contact"], rec["N1"], rec["N1_hydro"],
                       rec["N1_contact"], rec["N2"], rec["N2_hydro"], rec["N2_contact"],
                       rec["Z"], running, running_err))
    est = {q: mean_and_error(v) for q, v in samples.items()}

    # Stroboscopic MSD: <(dr/d)^2> = 6 D gamma_t (diffusive) or a faster-than-linear creep.
    lags = list(range(1, min(n_cycles, 40) + 1))
    msd_rows, pts = [], []
    for lag in lags:
        gt = lag * spc
        m = 6 * truth["D_eff"] * gt ** truth["slope"] * (1 + 0.03 * rng.gauss(0, 1))
        msd_rows.append((run.run_key, lag, gt, m, 0.35 * m, 0.4 * m, 0.25 * m))
        pts.append((gt, m))
    tail = pts[len(pts) // 2:]
    D = sum(g * m for g, m in tail) / (6 * sum(g * g for g, _ in tail))
    resid = [m - 6 * D * g for g, m in tail]
    D_err = (math.sqrt(sum(r * r for r in resid) / max(1, len(tail) - 1))
             / (6 * math.sqrt(sum(g * g for g, _ in tail)))) if len(tail) >= BATCH_MIN else None
    lx = [math.log(g) for g, _ in pts]
    ly = [math.log(m) for _, m in pts]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    slope = sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx if sxx > 0 else None

    def pair(q):
        return est[q]
    result = dict(
        eta_prime=pair("eta_prime"), eta_prime_hydro=pair("eta_prime_hydro"),
        eta_prime_contact=pair("eta_prime_contact"), eta_dprime=pair("eta_dprime"),
        eta_dprime_hydro=pair("eta_dprime_hydro"), eta_dprime_contact=pair("eta_dprime_contact"),
        eta_star=pair("eta_star"), eta_star_hydro=pair("hydro"),
        eta_star_contact=pair("contact"), N1=pair("N1"), N1_hydro=pair("N1_hydro"),
        N1_contact=pair("N1_contact"), N2=pair("N2"), N2_hydro=pair("N2_hydro"),
        N2_contact=pair("N2_contact"), Z=pair("Z"), D_eff=(D, D_err),
        D_x=(0.35 * D, D_err and 0.35 * D_err), D_y=(0.4 * D, D_err and 0.4 * D_err),
        D_z=(0.25 * D, D_err and 0.25 * D_err))
    steps = round(n_cycles * spc / SHEAR_RATE / dt)
    return dict(cycles=cycles, result=result, msd=msd_rows, msd_slope=slope, steps=steps,
                strain=n_cycles * spc, wall=wall, dt=dt, n_cycles=n_cycles)


def gofr_rows(run, rng):
    """g(h, theta): contacts and compressional-axis anisotropy grow with the amplitude."""
    gm = minimum_amplitude(run.protocol, run.phi, run.mu)
    above = smooth_step(run.gamma0, gm)
    order = above if run.protocol == "os" else 0.4 + 0.6 * above
    rows = []
    n_h, n_theta = 16, 36
    h_edges = [-0.02 + i * 0.02 for i in range(n_h + 1)]
    t_edges = [2 * math.pi * j / n_theta for j in range(n_theta + 1)]
    for i in range(n_h):
        h = 0.5 * (h_edges[i] + h_edges[i + 1])
        for j in range(n_theta):
            t = 0.5 * (t_edges[j] + t_edges[j + 1])
            near = math.exp(-max(h, 0) / 0.08)
            contact = order if h < 0.005 else 1.0
            g = (1 + 2.5 * order * near * (1 + 0.8 * math.cos(2 * (t - 3 * math.pi / 4)))) * contact
            if run.protocol == "os" and order < 0.2 and h < 0.03:
                g *= 0.2                      # absorbing state: pairs kept apart
            rows.append((run.run_key, h_edges[i], h_edges[i + 1], t_edges[j], t_edges[j + 1],
                         max(0.0, g * (1 + 0.05 * rng.gauss(0, 1)))))
    return rows


def convergence_rows():
    """Work-precision study: deviation ~ dt^p, cost ~ 1/dt, reference = smallest dt."""
    study = "os phi=0.55 mu=0.5 gamma0=1"
    eta_ref = 40.0
    rows = []
    for integrator, dts, order, cost in (("explicit", (4e-2, 2e-2, 1e-2, 5e-3), 2, 1.0),
                                         ("implicit", (0.2, 0.1, 0.05, 0.025), 1, 4.0),
                                         ("inertialess", (0.4, 0.2, 0.1, 0.05), 1, 6.0)):
        for dt in dts:
            wall = cost * 30.0 / dt
            eta = eta_ref * (1 + 3.0 * (dt / 0.1) ** order * (0.05 if order == 2 else 0.02))
            rows.append((study, integrator, dt, 0, wall, 30.0 / wall, round(30.0 / SHEAR_RATE / dt),
                         eta, 0.004 * eta, -12.0, 0.3, 3.1, 0.05, 0.01, 0.001, "done", None))
    rows.append((study, "explicit", 1e-3, 1, 30.0 / 1e-3, 1e-3, round(30.0 / SHEAR_RATE / 1e-3),
                 eta_ref, 0.004 * eta_ref, -12.0, 0.3, 3.1, 0.05, 0.01, 0.001, "done", None))
    return rows


GRID_TEXT = """# synthetic tiny sweep for the report tests
name = "synthetic-tiny"
protocols = ["ss", "os", "rs", "rrs"]
phi = [0.40, 0.55]
mu = [0.0, 0.2, 0.5]
gamma0 = [0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0]
"""


RESULT_QUANTITIES = ("eta_prime", "eta_prime_hydro", "eta_prime_contact", "eta_dprime",
                     "eta_dprime_hydro", "eta_dprime_contact", "eta_star", "eta_star_hydro",
                     "eta_star_contact", "N1", "N1_hydro", "N1_contact", "N2", "N2_hydro",
                     "N2_contact", "Z", "D_eff", "D_x", "D_y", "D_z")
CYCLE_COLUMNS = ("run_key", "cycle", "strain", "wall_seconds", "eta_prime", "eta_prime_hydro",
                 "eta_prime_contact", "eta_dprime", "eta_dprime_hydro", "eta_dprime_contact",
                 "eta_star", "eta_star_hydro", "eta_star_contact", "N1", "N1_hydro", "N1_contact",
                 "N2", "N2_hydro", "N2_contact", "Z", "eta_star_running", "eta_star_running_err")
CONVERGENCE_COLUMNS = ("study", "integrator", "dt", "is_reference", "wall_seconds",
                       "strain_per_second", "steps", "eta_star", "eta_star_err", "N2", "N2_err",
                       "Z", "Z_err", "D_eff", "D_eff_err", "status", "error")


def insert(con, table, columns, rows):
    con.executemany(f"INSERT INTO {table} ({', '.join(columns)}) "
                    f"VALUES ({', '.join('?' * len(columns))})", rows)


def fill(db_path):
    path = pathlib.Path(db_path)
    if path.exists():
        path.unlink()
    rng = random.Random(20240601)
    con = sqlite3.connect(path)
    for migration in migrations():
        con.executescript(migration.read_text())
    con.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
    # Named columns throughout: later migrations add columns (schema/002_*.sql and on).
    con.execute("INSERT INTO sweeps (sweep_id, grid_name, grid_text, started_at, finished_at, host, "
                "git_commit, build_flags, jobs) VALUES (1, 'synthetic-tiny', ?, "
                "'2024-06-01T08:00:00Z', '2024-06-01T20:30:00Z', 'testhost', 'abc1234', "
                "'Release -O2', 2)", (GRID_TEXT,))
    for run in grid():
        sim = simulate(run, rng)
        con.execute(
            "INSERT INTO runs (run_key, sweep_id, protocol, phi, mu, gamma0, theta0, seed, "
            "particles, radius_ratio, stokes, kn, kt, h_in, h_out, preshear_strain, min_strain, "
            "max_strain, target_error, integrator, dt, dt_halvings, model_version, params_json, "
            "status, attempts, error, steps, strain, wall_seconds, started_at, finished_at) "
            "VALUES (?,1,?,?,?,?,?,?,500,1.4,0.01,1e4,2857.142857,0.001,0.2,40,"
            "300,300,NULL,'explicit',?,0,'hlgd-1',?,'done',1,NULL,?,?,?,"
            "'2024-06-01T08:00:00Z','2024-06-01T09:00:00Z')",
            (run.run_key, run.protocol, run.phi, run.mu, run.gamma0, run.theta0, run.seed,
             sim["dt"], run.params_json, sim["steps"], sim["strain"], sim["wall"]))
        r = sim["result"]
        columns, values = ["run_key"], [run.run_key]
        for q in RESULT_QUANTITIES:
            columns += [q, q + "_err"]
            values += list(r[q])
        columns += ["msd_slope", "transient_cycles", "cycles"]
        values += [sim["msd_slope"], TRANSIENT_CYCLES, sim["n_cycles"] - TRANSIENT_CYCLES]
        insert(con, "results", columns, [values])
        insert(con, "cycles", CYCLE_COLUMNS, sim["cycles"])
        insert(con, "msd", ("run_key", "lag", "strain", "msd", "msd_x", "msd_y", "msd_z"), sim["msd"])
        if run.key() in GOFR_RUNS:
            insert(con, "gofr", ("run_key", "h_lo", "h_hi", "theta_lo", "theta_hi", "g"),
                   gofr_rows(run, rng))
    insert(con, "convergence", CONVERGENCE_COLUMNS, convergence_rows())
    con.commit()
    con.close()


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--db", required=True, help="database file to (re)create")
    fill(parser.parse_args(argv).db)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
