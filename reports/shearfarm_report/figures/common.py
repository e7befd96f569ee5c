"""Layouts the paper's figures share: one panel per phi with every protocol overlaid, or a grid
of phi (rows) by protocol (columns); plus the notes a figure leaves for the index."""
from dataclasses import dataclass, field

from .. import protocols
from ..points import by_curve, series_of
from . import style

PROTOCOL_LINES = {"os": "-", "rs": "--", "rrs": "-."}


@dataclass
class Drawing:
    figure: object = None        # a matplotlib Figure, or None when the data cannot support it
    notes: list = field(default_factory=list)
    reason: str = ""             # why there is no figure


@dataclass
class Tally:
    """Gaps met while drawing, reported once per figure."""
    missing: int = 0
    unknown: int = 0

    def add(self, counts):
        self.missing += counts[0]
        self.unknown += counts[1]

    def notes(self):
        out = []
        if self.missing:
            out.append(f"{self.missing} grid point(s) without a value (failed, unfinished or "
                       "NULL) are left as gaps, marked × on the x axis.")
        if self.unknown:
            out.append(f"{self.unknown} point(s) have no error bar: error unknown (marked ?).")
        return out


def line_for(series):
    return PROTOCOL_LINES.get(series.split("_")[0] if series not in PROTOCOL_LINES else series, ":")


def series_names(points):
    names = {}
    for p in points:
        names.setdefault(p.series, p.series_name)
    return names


def absent_notes(points, wanted=("os", "rs")):
    present = {p.series for p in points}
    return [f"No {protocols.NAMES[s]} runs: its curves are absent." for s in wanted
            if s not in present]


def has_values(points):
    """Whether a figure against gamma0 has anything to draw: a value of a periodic protocol
    (steady shear alone has no amplitude axis)."""
    return any(p.has_value and p.series != "ss" for p in points)


def panels_by_phi(points, ylabel, log_y, decorate=None, extra_handles=(), width=3.6, height=3.1):
    """One panel per phi, OS/RS/RRS curves coloured by mu, SS as dotted lines."""
    tally = Tally()
    phis = sorted({p.phi for p in points})
    fig, axes = style.panel_grid(1, len(phis), width, height)
    curves = by_curve(points)
    steady_drawn = False
    for ax, phi in zip(axes[0], phis):
        if decorate:
            decorate(ax, phi)
        for (series, cphi, mu), curve in curves.items():
            if cphi != phi:
                continue
            if series == "ss":
                steady_drawn |= style.steady_line(ax, curve[0], style.mu_colour(mu))
                continue
            tally.add(style.plot_curve(ax, curve, style.mu_colour(mu), style.protocol_marker(series),
                                       line=line_for(series), log_y=log_y))
        if log_y:
            style.log_y(ax)
        style.log_gamma0_axis(ax)
        ax.set_title(style.phi_title(phi))
    axes[0][0].set_ylabel(ylabel)
    names = series_names(points)
    handles = style.legend_handles(
        sorted({p.mu for p in points}),
        [(s, names[s]) for s in series_of(points) if s != "ss"],
        steady=steady_drawn, gaps=tally.missing > 0, unknown=tally.unknown > 0)
    handles += list(extra_handles)
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0),
               ncol=min(len(handles), 6))
    fig.tight_layout()
    return fig, tally


def grid_phi_by_series(points, ylabel, log_y, plot_point_sets=None, reference=True,
                       width=3.4, height=2.7, decorate=None):
    """Rows: phi; columns: each periodic protocol. `plot_point_sets` draws several quantities
    per curve (the viscosity budget); by default one curve per (protocol, phi, mu)."""
    tally = Tally()
    phis = sorted({p.phi for p in points})
    periodic = style.paper_columns(series_of(points))
    names = series_names(points)
    fig, axes = style.panel_grid(len(phis), len(periodic), width, height, sharex=True)
    curves = by_curve(points)
    steady_drawn = False
    for i, phi in enumerate(phis):
        for j, series in enumerate(periodic):
            ax = axes[i][j]
            if decorate:
                decorate(ax)
            if not any(s == series and cphi == phi for s, cphi, _ in curves):
                style.empty_panel(ax, f"no {names[series]} runs")
            for (s, cphi, mu), curve in curves.items():
                if cphi != phi:
                    continue
                if s == "ss" and reference:
                    steady_drawn |= style.steady_line(ax, curve[0], style.mu_colour(mu))
                elif s == series:
                    if plot_point_sets:
                        tally.add(plot_point_sets(ax, s, phi, mu))
                    else:
                        tally.add(style.plot_curve(ax, curve, style.mu_colour(mu),
                                                   style.protocol_marker(s), log_y=log_y))
            if log_y:
                style.log_y(ax)
            style.log_gamma0_axis(ax, label=(i == len(phis) - 1))
            ax.set_title(f"{names[series]}, {style.phi_title(phi)}")
            if j == 0:
                ax.set_ylabel(ylabel)
    return fig, axes, tally, steady_drawn, periodic, names
