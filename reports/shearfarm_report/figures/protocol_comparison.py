"""OS vs RS vs RRS where RRS was run (paper Figs. f:rheology_OS_RS_RRS, f:dynamics_rrs b,
f:contacts_amp, at phi = 0.55): viscosity budget, N1, N2, D_eff and Z, colour by protocol
(OS black, RS red, RRS blue), line style by mu."""
from matplotlib.lines import Line2D

from .. import protocols
from ..points import by_curve, collect, series_of
from ..quantities import D_EFF, ETA_STAR, ETA_STAR_CONTACT, ETA_STAR_HYDRO, N1, N2, Z
from . import style
from .common import Drawing, Tally

NAME = QUERY = "protocol_comparison"
TITLE = "OS, RS and RRS compared: viscosity budget, N1, N2, D_eff and Z"
PAPER = "Figs. 11-13 (f:rheology_OS_RS_RRS, f:dynamics_rrs, f:contacts_amp)"
PANELS = ((ETA_STAR, True), (N1, False), (N2, False), (D_EFF, True), (Z, False))
TITLES = {ETA_STAR.key: "viscosity budget", N1.key: "$N_1$", N2.key: "$N_2$",
          D_EFF.key: r"$D_\mathrm{eff}$", Z.key: "$Z$"}


def draw(rows):
    if not any(r["protocol"] == "rrs" for r in rows):
        return Drawing(reason="no RRS runs: nothing to compare OS and RS with")
    if not any(r["protocol"] == "rrs" and r["status"] == "done" for r in rows):
        return Drawing(reason="no RRS run is done yet")
    curves = {q.key: by_curve(collect(rows, q.key, q.err)) for q, _ in PANELS}
    parts = {q.key: by_curve(collect(rows, q.key, q.err)) for q in (ETA_STAR_CONTACT, ETA_STAR_HYDRO)}
    base = collect(rows, ETA_STAR.key, ETA_STAR.err)
    phis = sorted({p.phi for p in base if p.series.startswith("rrs")})
    mus = sorted({p.mu for p in base})
    series = series_of(base)
    names = {p.series: p.series_name for p in base}
    tally = Tally()
    # Per phi a 2 x 3 block: five quantities and the legend in the sixth place.
    fig, axes = style.panel_grid(2 * len(phis), 3, 3.6, 2.9)
    for i, phi in enumerate(phis):
        for j, (q, log_y) in enumerate(PANELS):
            ax = axes[2 * i + j // 3][j % 3]
            if q in (N1, N2):
                style.zero_line(ax)
            for (s, cphi, mu), curve in curves[q.key].items():
                if cphi != phi:
                    continue
                colour = style.protocol_colour(s)
                line = style.MU_LINESTYLES[mus.index(mu) % len(style.MU_LINESTYLES)]
                tally.add(style.plot_curve(ax, curve, colour, None if q is ETA_STAR else
                                           style.protocol_marker(s), line=line, log_y=log_y))
                if q is ETA_STAR:
                    for part, marker, fill in ((ETA_STAR_CONTACT, "o", False),
                                               (ETA_STAR_HYDRO, "*", True)):
                        tally.add(style.plot_curve(ax, parts[part.key].get((s, cphi, mu), []),
                                                   colour, marker, line="none", log_y=True,
                                                   fill=fill))
            if log_y:
                style.log_y(ax)
            style.log_gamma0_axis(ax)
            ax.set_ylabel(q.tex)
            ax.set_title(f"{TITLES[q.key]}, {style.phi_title(phi)}")
    handles = [Line2D([], [], color=style.protocol_colour(s), marker=style.protocol_marker(s),
                      label=names[s]) for s in series]
    handles += [Line2D([], [], color="0.3", linestyle=style.MU_LINESTYLES[k % 4],
                       label=style.mu_label(mu)) for k, mu in enumerate(mus)]
    handles += [Line2D([], [], color="0.3", marker="o", markerfacecolor="none", linestyle="none",
                       label="contact part"),
                Line2D([], [], color="0.3", marker="*", markersize=9, linestyle="none",
                       label="hydrodynamic part")]
    handles += style.legend_handles(gaps=tally.missing > 0, unknown=tally.unknown > 0)
    for i in range(len(phis)):
        legend_ax = axes[2 * i + 1][2]
        legend_ax.axis("off")
        legend_ax.legend(handles=handles, loc="center", fontsize=8)
    fig.tight_layout()
    notes = tally.notes()
    for p in ("os", "rs"):
        if p not in series:
            notes.append(f"No {protocols.NAMES[p]} runs at the RRS volume fractions.")
    return Drawing(fig, notes)
