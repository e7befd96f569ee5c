"""The critical strain amplitude of the reversible-irreversible transition fitted by Pine et al.
(2005) to experiments at phi <= 0.4: gamma_0c = C phi^-alpha (paper Sec. 3.2, Fig. D_eff)."""
import math

from . import formatting
from .tables import Column, Measured, Table

C, C_ERR = 0.14, 0.03
ALPHA, ALPHA_ERR = 1.93, 0.14


def critical_amplitude(phi):
    """(gamma_0c, its linearly propagated standard error, band low, band high).

    The band is the range of C phi^-alpha over C +- dC, alpha +- dalpha, the region the paper
    shades; since phi < 1, phi^-alpha grows with alpha, so the corners are (C-, alpha-) and
    (C+, alpha+)."""
    g = C * phi ** -ALPHA
    err = g * math.hypot(C_ERR / C, math.log(phi) * ALPHA_ERR)
    corners = [c * phi ** -a for c in (C - C_ERR, C + C_ERR) for a in (ALPHA - ALPHA_ERR,
                                                                         ALPHA + ALPHA_ERR)]
    return g, err, min(corners), max(corners)


def table(phis):
    t = Table("pine_critical_amplitude",
              "Critical amplitude γ0c = C φ^-α of Pine et al. (C = 0.14 ± 0.03, α = 1.93 ± 0.14)",
              [Column("phi", "φ", r"$\phi$", "text"),
               Column("gamma_0c", "γ0c", r"$\gamma_{0,c}$", "measured"),
               Column("gamma_0c_low", "band low", r"band low", "number"),
               Column("gamma_0c_high", "band high", r"band high", "number")])
    for phi in sorted(phis):
        g, err, lo, hi = critical_amplitude(phi)
        t.rows.append([formatting.phi(phi), Measured(g, err), lo, hi])
    t.notes.append("Error: C and α uncertainties propagated linearly; band: the range of "
                   "C φ^-α over C ± ΔC, α ± Δα (the shaded region of the D_eff figure). "
                   "Fitted to experiments at φ ≤ 0.4: an extrapolation above.")
    return t
