"""Work-precision diagram of the integrator study (convergence table): relative deviation of
eta* from the reference run against wall time, one curve per integrator, one panel per study.
The reference run's own relative error is the floor below which deviations are noise."""
from . import style
from .common import Drawing

NAME = QUERY = "work_precision"
TITLE = "Work-precision: deviation of η* from the reference run against wall time"
PAPER = "none (integrator and time-step study, shearfarm converge)"
INTEGRATOR_MARKERS = ("o", "s", "^", "D", "v", "P")


def draw(rows):
    if not rows:
        return Drawing(reason="the convergence table is empty (no `shearfarm converge` study)")
    usable = [r for r in rows if not r["is_reference"] and r["status"] == "done"
              and r["rel_deviation"] is not None and r["wall_seconds"] > 0]
    if not usable:
        return Drawing(reason="no converged runs with a reference to compare against")
    studies = sorted({r["study"] for r in usable})
    ncols = min(2, len(studies))   # two panels a row (the default study has four scenes)
    nrows = (len(studies) + ncols - 1) // ncols
    fig, axes = style.panel_grid(nrows, ncols, 4.6, 3.8)
    flat = [ax for row in axes for ax in row]
    for ax in flat[len(studies):]:
        ax.set_visible(False)
    notes = []
    for ax, study in zip(flat, studies):
        mine = [r for r in usable if r["study"] == study]
        integrators = sorted({r["integrator"] for r in mine})
        zero = 0
        for k, integ in enumerate(integrators):
            pts = sorted((r["wall_seconds"], r["rel_deviation"], r["dt"]) for r in mine
                         if r["integrator"] == integ)
            zero += sum(1 for _, d, _ in pts if d <= 0)
            pts = [p for p in pts if p[1] > 0]
            if not pts:
                continue
            w, d, dt = zip(*pts)
            ax.plot(w, d, marker=INTEGRATOR_MARKERS[k % len(INTEGRATOR_MARKERS)], label=integ)
            for wi, di, dti in pts:
                ax.annotate(f"{dti:g}", (wi, di), textcoords="offset points", xytext=(3, 3),
                            fontsize=6)
        ref = next((r for r in rows if r["study"] == study and r["is_reference"]), None)
        if ref and ref["eta_star"] and ref["eta_star_err"]:
            floor = ref["eta_star_err"] / abs(ref["eta_star"])
            ax.axhline(floor, color="0.4", linestyle=":", label="reference rel. error")
            if ref["wall_seconds"] and ref["wall_seconds"] > 0:   # what the reference cost
                ax.plot([ref["wall_seconds"]], [floor], marker="*", markersize=10, color="k",
                        linestyle="none", label=f"{ref['integrator']} reference (dt {ref['dt']:g})")
        elif ref and ref["wall_seconds"] and ref["wall_seconds"] > 0:
            # too few cycles for a standard error: no floor, but still what the reference cost
            ax.axvline(ref["wall_seconds"], color="k", linestyle="--", linewidth=0.8,
                       label=f"{ref['integrator']} reference cost (dt {ref['dt']:g}; no std. error)")
        if zero:
            notes.append(f"{study}: {zero} run(s) equal to the reference (zero deviation) "
                         "not drawn on the log axis.")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel(r"$|\eta^* - \eta^*_\mathrm{ref}| / \eta^*_\mathrm{ref}$")
        ax.set_title(study, fontsize=9)
        ax.grid(True, which="major", alpha=0.25, linewidth=0.6)
        ax.legend(title="integrator (labels: dt)")
    fig.tight_layout()
    failed = [r for r in rows if r["status"] != "done"]
    if failed:
        notes.append(f"{len(failed)} study run(s) not done: " + "; ".join(
            f"{r['integrator']} dt={r['dt']:g} ({r['status']})" for r in failed))
    return Drawing(fig, notes)
