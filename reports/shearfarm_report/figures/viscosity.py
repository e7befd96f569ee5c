"""eta_r* against gamma0 (paper Fig. f:comp_viscosities_OS_RS): OS circles, RS stars, SS dotted
lines, colour by mu, one panel per phi."""
from ..points import collect
from ..quantities import ETA_STAR
from .common import Drawing, absent_notes, has_values, panels_by_phi

NAME = QUERY = "viscosity"
TITLE = "Relative complex viscosity η_r* against strain amplitude γ0"
PAPER = "Fig. 3 (f:comp_viscosities_OS_RS)"


def draw(rows):
    points = collect(rows, ETA_STAR.key, ETA_STAR.err)
    if not has_values(points):
        return Drawing(reason="no η* values of a periodic protocol (OS, RS, RRS) in the database")
    fig, tally = panels_by_phi(points, ETA_STAR.tex, log_y=True)
    return Drawing(fig, absent_notes(points, ("ss", "os", "rs")) + tally.notes())
