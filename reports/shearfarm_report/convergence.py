"""The work-precision table of the integrator study (convergence table, `shearfarm converge`):
how far each (integrator, dt) lands from the study's reference in eta*, N2, Z and D_eff, in units
of the combined standard error, and what it cost (wall time, strain per wall-second, speed-up
over the reference)."""
import math

from .tables import Column, Measured, Table

QUANTITIES = ("eta_star", "N2", "Z", "D_eff")


def deviation_sigma(row, q):
    """(x - x_ref) / sqrt(err^2 + err_ref^2); None when unknown (no value or no error)."""
    x, ref = row.get(q), row.get(f"{q}_reference")
    if x is None or ref is None:
        return None
    errs = [e for e in (row.get(f"{q}_err"), row.get(f"{q}_reference_err"))
            if e is not None and math.isfinite(e)]
    e = math.hypot(*errs) if errs else 0.0
    return (x - ref) / e if e > 0 else None


def table(rows):
    t = Table("work_precision",
              "Work-precision: deviation from the reference run against cost",
              [Column("study", "study", "study", "text"),
               Column("integrator", "integrator", "integrator", "text"),
               Column("dt", "dt", r"$\Delta t$", "number"),
               Column("is_reference", "reference", "ref.", "text"),
               Column("status", "status", "status", "text"),
               Column("wall_seconds", "wall [s]", "wall [s]", "number"),
               Column("strain_per_second", "strain/s", "strain/s", "number"),
               Column("speedup", "× reference", r"$\times$ ref.", "number"),
               Column("eta_star", "η*", r"$\eta_r^*$", "measured"),
               Column("rel_deviation", "|η* − η*_ref| / η*_ref", r"rel.\ dev.", "number"),
               Column("eta_star_sigma", "η* dev/σ", r"$\eta^*$ dev/$\sigma$", "number"),
               Column("N2_sigma", "N2 dev/σ", r"$N_2$ dev/$\sigma$", "number"),
               Column("Z_sigma", "Z dev/σ", r"$Z$ dev/$\sigma$", "number"),
               Column("D_eff_sigma", "D_eff dev/σ", r"$D_\mathrm{eff}$ dev/$\sigma$", "number")])
    for r in rows:
        ref_sps = r.get("reference_strain_per_second")
        speedup = r["strain_per_second"] / ref_sps if ref_sps else None
        t.rows.append([r["study"], r["integrator"], r["dt"], "yes" if r["is_reference"] else "",
                       r["status"], r["wall_seconds"], r["strain_per_second"], speedup,
                       Measured(r["eta_star"], r["eta_star_err"], r["status"]),
                       r["rel_deviation"]] + [deviation_sigma(r, q) for q in QUANTITIES])
    if rows and not any(r["is_reference"] for r in rows):
        t.notes.append("No reference run: deviations unknown.")
    t.notes.append("dev/σ: deviation from the reference in units of the combined standard error "
                   "(empty where an error is unknown, e.g. fewer than 8 steady cycles).")
    if any(r["integrator"] == "inertialess" for r in rows):
        t.notes.append("inertialess: the St -> 0 limit, against a reference at the scene's St; its deviations "
                       "include the physical effect of that inertia (docs/time-step.md).")
    failed = [r for r in rows if r["status"] != "done"]
    for r in failed:
        t.notes.append(f"{r['study']} {r['integrator']} dt={r['dt']:g}: {r['status']}"
                       + (f" ({r['error']})" if r["error"] else ""))
    return t
