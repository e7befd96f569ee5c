"""The work-precision table of the integrator study (convergence table, `shearfarm converge`):
how far each (integrator, dt) lands from the study's reference eta*, and what it cost."""
from .tables import Column, Measured, Table


def table(rows):
    t = Table("work_precision",
              "Work-precision: deviation of η* from the reference run against wall time",
              [Column("study", "study", "study", "text"),
               Column("integrator", "integrator", "integrator", "text"),
               Column("dt", "dt", r"$\Delta t$", "number"),
               Column("is_reference", "reference", "ref.", "text"),
               Column("status", "status", "status", "text"),
               Column("wall_seconds", "wall [s]", "wall [s]", "number"),
               Column("steps", "steps", "steps", "number"),
               Column("eta_star", "η*", r"$\eta_r^*$", "measured"),
               Column("rel_deviation", "|η* − η*_ref| / η*_ref", r"rel.\ dev.", "number")])
    for r in rows:
        t.rows.append([r["study"], r["integrator"], r["dt"], "yes" if r["is_reference"] else "",
                       r["status"], r["wall_seconds"], r["steps"],
                       Measured(r["eta_star"], r["eta_star_err"], r["status"]),
                       r["rel_deviation"]])
    if rows and not any(r["is_reference"] for r in rows):
        t.notes.append("No reference run: deviations unknown.")
    failed = [r for r in rows if r["status"] != "done"]
    for r in failed:
        t.notes.append(f"{r['study']} {r['integrator']} dt={r['dt']:g}: {r['status']}"
                       + (f" ({r['error']})" if r["error"] else ""))
    return t
