"""The validation's published numbers and laws, each with its source (SOURCES, quoted in full at
the end of validation.md), and which of them were verified."""
import math

PAPER = "paper (rotary-shear-flows.tex)"
GRIDS = {"quick": ("validate-quick",), "full": ("validate-full", "paper")}


# --- published numbers (each with its source; see SOURCES) -------------------------------------
# Jamming fractions of the bidisperse (a2 = 1.4 a1) lubrication + contact model class, as quoted
# for Mari et al. 2014: frictionless phi_J^0 ~ 0.66, frictional (mu = 1) phi_J^mu ~ 0.58. Not
# verified (SOURCES, "Mari 2014"); the frictional value used, 0.585, is Boyer et al.'s phi_m.
PHI_J = {0.0: 0.66, "frictional": 0.585}
# Boyer, Guazzelli & Pouliquen (2011) mu(J) fit to pressure-imposed experiments (constants not
# verified: SOURCES, "Boyer 2011").
BGP = dict(mu1=0.32, mu2=0.7, J0=0.005, phi_m=0.585)
# Dai, Bertevas, Qi & Tanner (2013), best estimates over 0.1 <= phi <= 0.45, agreeing with
# Zarraga, Hill & Leighton (2000) over 0.3-0.45 (verified in the abstract: SOURCES, "Dai 2013").
N2_OVER_TAU = -4.4   # times phi^3
N1_OVER_TAU = -0.8   # times phi^3
# Contact share of eta* that is resolvable: the paper grid's target relative error of eta*.
CONTACT_SHARE = 0.02
# Z of a contact-free (absorbing) state, as a share of the same curve's irreversible Z: the
# paper plots Z on that scale, where 5% of it cannot be told from 0.
ZERO_Z_SHARE = 0.05

# Measured strain below which an MSD slope or a g(h, theta) is a transient, not a verdict: the
# paper measures 300-600; a third of its minimum.
MIN_DYNAMIC_STRAIN = 100

# Batchelor & Green (1972): O(phi^2) coefficient; 7.6 pure straining, 5.2 the simple-shear value
# quoted for an assumed closed-orbit distribution (both not verified: SOURCES).
BATCHELOR_STRAIN, BATCHELOR_SHEAR = 7.6, 5.2

SOURCES = [
    ("paper", "Rotary shear flows of dense suspensions: ../shared/paper/rotary-shear-flows.tex, "
     "§3.1 Rheology (η*, γ0,m, N1, N2, contact budget), §3.2 Dynamics (MSD, D_eff), §3.3 "
     "Microstructure (Z, g(h, θ)), §3.4 RRS."),
    ("Pine 2005", "D. J. Pine, J. P. Gollub, J. F. Brady, A. M. Leshansky, Nature 438, 997 (2005): "
     "γ0c = C φ^-α, C = 0.14 ± 0.03, α = 1.93 ± 0.14 (as used by the paper, Fig. D_eff). Not "
     "verified: no stored copy of the paper's text was found; a later simulation abstract "
     "(Ge et al., https://www.bzpeer.com/authors/zhouyang-ge-arxiv-b4fe013cd9) reports the same "
     "form, γc ~ φ^-2."),
    ("Mari 2014", "R. Mari, R. Seto, J. F. Morris, M. M. Denn, J. Rheol. 58, 1693 (2014) "
     "(volume and page as in https://pubs.aip.org/sor/jor/article/58/6/1693/661041), "
     "arXiv:1403.6793, https://ar5iv.labs.arxiv.org/html/1403.6793: lubrication + frictional "
     "contact simulations of the same model class (bidisperse 1:1.4). Verified (abstract, on "
     "both pages): friction lowers the jamming fraction and shear thickening is the crossover "
     "from the frictionless to the frictional rheology. Not verified: the jamming fractions "
     "φJ ≈ 0.66 frictionless and ≈ 0.58 frictional (μ = 1) are not in the abstract and no stored "
     "copy of the body was found; the frictional value used, 0.585, is Boyer et al.'s φm. No "
     "published η_r(φ) of this model class was read either: a FAIL of ss-viscosity is against "
     "the empirical laws with these unverified φJ."),
    ("Boyer 2011", "F. Boyer, É. Guazzelli, O. Pouliquen, Phys. Rev. Lett. 107, 188301 (2011) "
     "(citation as listed at https://hal-ifp.archives-ouvertes.fr/hal-01858827v1/html_references): "
     "μ(J) = μ1 + (μ2 − μ1)/(1 + J0/J) + J + (5/2) φm J^1/2, φ(J) = φm/(1 + J^1/2), "
     "η_s = μ/J; μ1 = 0.32, μ2 = 0.7, J0 = 0.005, φm = 0.585. Verified: the μ(J), φ(J) "
     "framework with J = η_f γ̇/P (Tapia, Pouliquen & Guazzelli, "
     "https://ar5iv.labs.arxiv.org/html/1904.12633, introduction). Not verified: the fit's "
     "form and its four constants (no stored copy of the letter was found)."),
    ("laws", "Maron & Pierce (1956) (1 − φ/φm)^-2; Krieger & Dougherty (1959) (1 − φ/φm)^-2.5φm; "
     "Eilers (1941) [1 + 1.25 φ/(1 − φ/φm)]^2; each with the φJ of the model class quoted for "
     "Mari 2014 (not verified, above)."),
    ("Dai 2013", "S.-C. Dai, E. Bertevas, F. Qi, R. I. Tanner, J. Rheol. 57, 493 (2013), "
     "'Viscometric functions for noncolloidal sphere suspensions with Newtonian matrices'. "
     "Verified in the abstract (https://scilit.net/publications/3df3d8ce4b8d1b2a983475021c599916): "
     "N2/τ ≈ −4.4 φ³ and N1/τ ≈ −0.8 φ³ (best estimates) for 0.1 ≤ φ ≤ 0.45, N2 ∝ τ, N1 "
     "scattering more, N2 in agreement with Zarraga, Hill & Leighton, J. Rheol. 44, 185 (2000) "
     "over 0.3-0.45. Not verified: the volume and page 57, 493. Not verified either: the band "
     "N2/τ between −0.1 and −0.2 at φ = 0.4-0.5 with N1 small, quoted for Couturier et al. "
     "(2011) and Dbouk, Lobry & Lemaire, J. Fluid Mech. 715, 239 (2013) (that citation as "
     "listed at "
     "https://hal-ifp.archives-ouvertes.fr/hal-01858827v1/html_references): no stored copy of "
     "either abstract or text was found."),
    ("Seto 2018", "R. Seto, G. G. Giusteri, J. Fluid Mech. 857, 200 (2018), doi "
     "10.1017/jfm.2018.743, 'Normal stress differences in dense suspensions'. Verified in the "
     "abstract (https://homsy-staging.cambridgecore.org/core/journals/journal-of-fluid-mechanics/"
     "article/normal-stress-differences-in-dense-suspensions/A94290B3F003939D28E9CE906B42DD06): "
     "lubrication + frictional contact simulations; the synergy of hydrodynamic and contact "
     "forces gives negative contributions to N1, positive N1 near jamming is beyond the "
     "hard-sphere limit, and the anisotropy due to the planarity of the shear vanishes near "
     "jamming without friction and stays finite with it. Not verified: the volume and page; "
     "and no N2/σ value of this or any other simulation of lubrication + frictional contact "
     "was found in a stored copy (searched: Mari 2014, Gallier et al. 2014, Singh et al. "
     "2018, whose abstract at https://pubs.aip.org/sor/jor/article/62/2/457/241458 gives no "
     "value), so whether the model's N2/σ at φ = 0.5, μc = 0.5 differs from the experiments "
     "by the model class or by shearfarm is not decided here."),
    ("Jeffrey & Onishi 1984", "D. J. Jeffrey, Y. Onishi, J. Fluid Mech. 139, 261 (1984): exact "
     "two-sphere resistance functions; near contact X11A = g1/ξ + g2 ln(1/ξ) + A11X(λ) + O(ξ ln ξ) "
     "with g1 = 2λ²/(1+λ)³, g2 = λ(1+7λ+λ²)/(5(1+λ)³); Y11A: g2 = 4λ(2+λ+2λ²)/(15(1+λ)³); "
     "Y11B: −λ(4+λ)/(5(1+λ)²); Y11C: 2λ/(5(1+λ)); Y12C: λ²/(10(1+λ)) (a1³ normalisation), "
     "ξ = 2h/(a1 + a2). Verified: all five coefficients against A. K. Townsend's corrected "
     "forms (arXiv:1802.08226, https://ar5iv.labs.arxiv.org/html/1802.08226; code "
     "github.com/Pecnut/stokesian-dynamics, find_resistance_scalars/functions_nearfield.py, "
     "same ξ), and all but X11A's g2 (which LF_DEM does not use) against LF_DEM's "
     "LubricationFunctions.h (github.com/ryseto/LF_DEM; Y12C as its g4_YC times (1+λ)³/8). "
     "O(1) constants for λ = 1, re-computed from Townsend's series (AX11, AY11, CY11 of that "
     "file): A11X = 0.99542, A11Y = 0.99832, C11Y = 0.70283 at the file's truncation M = 100 "
     "(0.99538, 0.99832, 0.70285 at M = 150), i.e. 0.9954, 0.9983, 0.7028 "
     "(X11A = 1/(4ξ) + 9/40 ln(1/ξ) + 0.995). Not re-read: J&O's own tables."),
    ("Einstein, Batchelor & Green", "A. Einstein, Ann. Phys. 19, 289 (1906); 34, 591 (1911): "
     "η_r = 1 + 2.5 φ. G. K. Batchelor, J. T. Green, J. Fluid Mech. 56, 401 (1972), 'The "
     "determination of the bulk stress in a suspension of spherical particles to order c²': "
     "7.6 φ² in pure straining; in simple shear the closed trajectories leave the O(φ²) term "
     "undetermined by hydrodynamics alone (5.2 φ² is the value quoted for an assumed "
     "distribution); G. K. Batchelor, J. Fluid Mech. 83, 97 (1977): 6.2 φ² with strong Brownian "
     "motion. Verified (abstract, http://journals.cambridge.org/action/displayAbstract?"
     "fromPage=online&aid=385069&fileId=S0022112072002435): title, and that in a region of "
     "closed trajectories hydrodynamics alone does not determine the pair probability. Not "
     "verified: 7.6, 5.2 and 6.2 (the stored abstract ends before its numbers), nor the "
     "Einstein pages."),
]

# O(1) constants of the exact functions for equal spheres (Jeffrey & Onishi 1984), re-computed
# from Townsend's corrected series (SOURCES).
JO_CONSTANT_EQUAL = {"X11A": 0.9954, "Y11A": 0.9983, "Y11C": 0.7028}


def jo_singular(function, lam, xi):
    """The singular terms of Jeffrey & Onishi's near-contact form, normalised as in
    sweep/validation.hpp."""
    L = math.log(1 / xi)
    b1 = 1 + lam
    if function == "X11A":
        return 2 * lam ** 2 / b1 ** 3 / xi + lam * (1 + 7 * lam + lam ** 2) / (5 * b1 ** 3) * L
    if function == "Y11A":
        return 4 * lam * (2 + lam + 2 * lam ** 2) / (15 * b1 ** 3) * L
    if function == "Y11B":
        return -lam * (4 + lam) / (5 * b1 ** 2) * L
    if function == "Y11C":
        return 2 * lam / (5 * b1) * L
    if function == "Y12C":
        return lam ** 2 / (10 * b1) * L
    raise ValueError(function)


# --- the empirical laws of dense suspensions, with the jamming fractions above ---------------

def law_values(phi, mu):
    pm = PHI_J[0.0] if mu == 0 else PHI_J["frictional"]
    x = 1 - phi / pm
    if x <= 0:
        return {}
    out = {"Maron-Pierce": x ** -2, "Krieger-Dougherty": x ** (-2.5 * pm),
           "Eilers": (1 + 1.25 * phi / x) ** 2}
    if mu > 0:
        out["Boyer μ(J)"] = bgp_viscosity(phi)
    return out


def bgp_viscosity(phi):
    """eta_s = mu(J)/J at the J where phi(J) = phi_m/(1 + J^1/2) equals phi."""
    p = BGP
    if phi >= p["phi_m"]:
        return math.inf
    J = (p["phi_m"] / phi - 1) ** 2
    mu = p["mu1"] + (p["mu2"] - p["mu1"]) / (1 + p["J0"] / J) + J + 2.5 * p["phi_m"] * J ** 0.5
    return mu / J
