"""Coordination number Z against gamma0 (paper Fig. f:contacts_cyc_amp_fric_phi_OS_RS): rows
phi, columns protocol (OS left, RS right), colour by mu, SS dotted."""
from ..points import collect
from ..quantities import Z
from . import style
from .common import Drawing, absent_notes, grid_phi_by_series, has_values

NAME = QUERY = "coordination"
TITLE = "Coordination number Z against γ0"
PAPER = "Fig. 9 (f:contacts_cyc_amp_fric_phi_OS_RS)"


def draw(rows):
    points = collect(rows, Z.key, Z.err)
    if not has_values(points):
        return Drawing(reason="no Z values of a periodic protocol in the database")
    fig, axes, tally, steady, periodic, names = grid_phi_by_series(points, Z.tex, log_y=False)
    handles = style.legend_handles(sorted({p.mu for p in points}),
                                   [(s, names[s]) for s in periodic], steady=steady,
                                   gaps=tally.missing > 0, unknown=tally.unknown > 0)
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0),
               ncol=min(len(handles), 7))
    fig.tight_layout()
    return Drawing(fig, absent_notes(points) + tally.notes())
