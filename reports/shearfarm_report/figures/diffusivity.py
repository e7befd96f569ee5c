"""D_eff against gamma0 on log-log axes (paper Fig. f:deff_amp), one panel per phi, with the
critical amplitude of Pine et al. shaded (the range over C and alpha uncertainties)."""
from matplotlib.patches import Patch

from .. import pine
from ..points import collect
from ..quantities import D_EFF
from .common import Drawing, absent_notes, has_values, panels_by_phi

NAME = QUERY = "diffusivity"
TITLE = "Effective diffusivity D_eff against γ0, with the Pine et al. critical amplitude"
PAPER = "Fig. 8 (f:deff_amp)"


def shade_pine(ax, phi):
    g, _, lo, hi = pine.critical_amplitude(phi)
    ax.axvspan(lo, hi, color="tab:orange", alpha=0.18, linewidth=0)
    ax.axvline(g, color="tab:orange", linestyle="--", linewidth=1.0)


def draw(rows):
    points = collect(rows, D_EFF.key, D_EFF.err)
    if not has_values(points):
        return Drawing(reason="no D_eff values of a periodic protocol in the database")
    band = Patch(color="tab:orange", alpha=0.3,
                 label=r"Pine et al. $\gamma_{0,c} = C\phi^{-\alpha}$")
    fig, tally = panels_by_phi(points, D_EFF.tex, log_y=True, decorate=shade_pine,
                               extra_handles=[band])
    notes = absent_notes(points) + tally.notes()
    nonpositive = sum(1 for p in points if p.has_value and p.value <= 0)
    if nonpositive:
        notes.append(f"{nonpositive} D_eff value(s) ≤ 0 cannot be drawn on the log axis.")
    return Drawing(fig, notes)
