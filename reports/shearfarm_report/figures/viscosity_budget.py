"""The viscosity budget (paper Fig. f:stress_budget_OS_RS): total eta* (solid lines), contact
part (circles), hydrodynamic part (stars); rows phi, columns protocol, colour by mu."""
from matplotlib.lines import Line2D

from ..points import by_curve, collect
from ..quantities import ETA_STAR, ETA_STAR_CONTACT, ETA_STAR_HYDRO
from . import style
from .common import Drawing, absent_notes, grid_phi_by_series, has_values

NAME = QUERY = "viscosity_budget"
TITLE = "Viscosity budget: total, contact and hydrodynamic parts of η_r*"
PAPER = "Fig. 4 (f:stress_budget_OS_RS)"


def draw(rows):
    total = collect(rows, ETA_STAR.key, ETA_STAR.err)
    parts = {"total": by_curve(total),
             "contact": by_curve(collect(rows, ETA_STAR_CONTACT.key, ETA_STAR_CONTACT.err)),
             "hydro": by_curve(collect(rows, ETA_STAR_HYDRO.key, ETA_STAR_HYDRO.err))}
    if not has_values(total):
        return Drawing(reason="no η* values of a periodic protocol (OS, RS, RRS) in the database")

    def plot_parts(ax, series, phi, mu):
        colour = style.mu_colour(mu)
        key = (series, phi, mu)
        m, u = style.plot_curve(ax, parts["total"][key], colour, None, log_y=True)
        # Contact and hydrodynamic parts: markers only, as in the paper.
        mc, uc = style.plot_curve(ax, parts["contact"].get(key, []), colour, "o", line="none",
                                  log_y=True, fill=False)
        mh, uh = style.plot_curve(ax, parts["hydro"].get(key, []), colour, "*", line="none",
                                  log_y=True)
        return m, u + uc + uh

    fig, axes, tally, _, _, _ = grid_phi_by_series(total, r"$\eta_r^*$", log_y=True,
                                                   plot_point_sets=plot_parts, reference=False)
    handles = style.legend_handles(sorted({p.mu for p in total}), gaps=tally.missing > 0,
                                   unknown=tally.unknown > 0)
    handles += [Line2D([], [], color="0.3", label="total"),
                Line2D([], [], color="0.3", marker="o", markerfacecolor="none", linestyle="none",
                       label="contact"),
                Line2D([], [], color="0.3", marker="*", markersize=9, linestyle="none",
                       label="hydrodynamic")]
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0),
               ncol=min(len(handles), 7))
    fig.tight_layout()
    return Drawing(fig, absent_notes(total) + tally.notes())
