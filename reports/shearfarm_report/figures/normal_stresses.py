"""N1 and N2 against gamma0 (paper Figs. f:stress_diff_rs and f:stress_diff_os): rows phi,
a column pair (N1, N2) per protocol, SS dotted, the yellow dashed zero line."""
from ..points import by_curve, collect, series_of
from ..quantities import N1, N2
from . import style
from .common import Drawing, Tally, absent_notes, has_values, series_names

NAME = QUERY = "normal_stresses"
TITLE = "Normal stress differences N1 and N2 against γ0"
PAPER = "Figs. 5 and 6 (f:stress_diff_rs, f:stress_diff_os)"


def draw(rows):
    first, second = collect(rows, N1.key, N1.err), collect(rows, N2.key, N2.err)
    if not (has_values(first) or has_values(second)):
        return Drawing(reason="no N1 or N2 values of a periodic protocol in the database")
    tally = Tally()
    phis = sorted({p.phi for p in first})
    periodic = style.paper_columns(series_of(first))
    names = series_names(first)
    fig, axes = style.panel_grid(len(phis), 2 * len(periodic), 3.0, 2.6, sharex=True)
    steady_drawn = False
    for q, points in ((N1, first), (N2, second)):
        curves = by_curve(points)
        offset = 0 if q is N1 else 1
        for i, phi in enumerate(phis):
            for j, series in enumerate(periodic):
                ax = axes[i][2 * j + offset]
                style.zero_line(ax)
                if not any(s == series and cphi == phi for s, cphi, _ in curves):
                    style.empty_panel(ax, f"no {names[series]} runs")
                for (s, cphi, mu), curve in curves.items():
                    if cphi != phi:
                        continue
                    if s == "ss":
                        steady_drawn |= style.steady_line(ax, curve[0], style.mu_colour(mu))
                    elif s == series:
                        tally.add(style.plot_curve(ax, curve, style.mu_colour(mu),
                                                   style.protocol_marker(s)))
                style.log_gamma0_axis(ax, label=(i == len(phis) - 1))
                ax.set_title(f"{q.name}, {names[series]}, {style.phi_title(phi)}")
                ax.set_ylabel(q.tex)
    handles = style.legend_handles(sorted({p.mu for p in first}),
                                   [(s, names[s]) for s in periodic], steady=steady_drawn,
                                   gaps=tally.missing > 0, unknown=tally.unknown > 0)
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0),
               ncol=min(len(handles), 7))
    fig.tight_layout()
    notes = absent_notes(first) + tally.notes()
    if "os" in periodic:
        notes.append(OS_RATE_NOTE)
    return Drawing(fig, notes)


# Why OS's curves end below the SS line: the scaling, not the physics.
OS_RATE_NOTE = ("OS N1 and N2 are cycle means over η0 γ̇0, the rate's amplitude; the rate's magnitude "
                "averages 2γ̇0/π over a cycle, so a rate-independent (Stokes) response saturates at "
                "2/π = 0.64 of its SS value at large γ0. RS and RRS keep |γ̇| = γ̇0.")
