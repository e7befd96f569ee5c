"""Checks against independent published results: steady-shear viscosity and normal stresses,
two-sphere resistances (Jeffrey & Onishi) and the dilute limit (Einstein, Batchelor & Green)."""
import math

import numpy as np

from .. import formatting
from .common import FAIL, PASS, UNDECIDED, Check, combine, known, m
from .sources import (BATCHELOR_STRAIN, JO_CONSTANT_EQUAL, N1_OVER_TAU, N2_OVER_TAU, PHI_J,
                      jo_singular, law_values)


def check_ss_viscosity(data):
    rows, verdicts, shape = [], [], []
    ss = [p for p in data.eta if p.series == "ss" and p.has_value and p.phi >= 0.25]
    for mu in sorted({p.mu for p in ss}):
        pts = sorted((p for p in ss if p.mu == mu), key=lambda p: p.phi)
        for p in pts:
            laws = law_values(p.phi, mu)
            if not laws:
                continue
            lo, hi = min(laws.values()), max(laws.values())
            err = p.err if p.err is not None else None
            ratio = ", ".join(f"{k} {p.value / v:.2f}" for k, v in laws.items())
            if err is None:
                verdicts.append(UNDECIDED)
            else:
                verdicts.append(PASS if lo - 2 * err <= p.value <= hi + 2 * err else FAIL)
            rows.append(f"μc {formatting.parameter(mu)} φ {formatting.phi(p.phi)}: η_r {m(p)}; "
                        f"measured/law: {ratio}")
        fit = [p for p in pts if law_values(p.phi, mu)]
        if len(fit) >= 3:
            pm = PHI_J[0.0] if mu == 0 else PHI_J["frictional"]
            x = np.log([1 - p.phi / pm for p in fit])
            y = np.log([p.value for p in fit])
            k = float(np.polyfit(x, y, 1)[0])
            shape.append(PASS if -2.6 <= k <= -1.4 else FAIL)
            rows.append(f"μc {formatting.parameter(mu)}: η_r ∝ (1 − φ/φJ)^{k:.2f} over "
                        f"{len(fit)} φ (laws: −2 Maron-Pierce, {-2.5 * pm:.2f} Krieger-Dougherty)")
        else:
            shape.append(UNDECIDED)
            rows.append(f"μc {formatting.parameter(mu)}: {len(fit)} φ, the shape needs ≥ 3")
    verdict = combine(verdicts + shape) if verdicts else UNDECIDED
    parts = f" Verdicts: values {combine(verdicts)}, shape {combine(shape)}."
    return Check(
        "ss-viscosity", "literature",
        "Steady-shear relative viscosity against φ, frictionless and frictional, follows the "
        "empirical laws of dense non-Brownian suspensions with the jamming fractions published "
        "for this model class.",
        "Maron-Pierce, Krieger-Dougherty, Eilers with φJ = 0.66 (μc = 0) and 0.585 (frictional) "
        "as quoted for Mari et al. 2014 (not verified; 0.585 is Boyer et al.'s φm); Boyer et "
        "al. 2011 μ(J) for frictional particles (constants not verified)",
        "; ".join(rows) or "no SS runs at φ ≥ 0.25",
        "At each φ, η_r within the spread of the laws (their lowest to highest value, ± 2σ): the "
        "laws disagree among themselves by that much, so a tighter band would pick one. Shape: "
        "the exponent of (1 − φ/φJ) fitted over ≥ 3 φ within [−2.6, −1.4] (the laws' exponents "
        "−1.5 to −2.5 near jamming). μc = 0.5 is compared with the frictional φJ of μ = 1 "
        "(Mari 2014), a lower bound of its jamming fraction's shift." + parts,
        verdict,
        "SS at ≥ 3 φ between 0.30 and 0.57 for μc = 0 and 0.5 with η errors (validate-full).",
        "ss_viscosity")


def check_ss_normal_stresses(data):
    rows, verdicts = [], []
    for p in [q for q in data.eta if q.series == "ss" and q.has_value and q.phi >= 0.25]:
        n1 = data.steady(data.n1, p.phi, p.mu)
        n2 = data.steady(data.n2, p.phi, p.mu)
        if n1 is None or n2 is None:
            continue
        r1, r2 = n1.value / p.value, n2.value / p.value
        e2 = None if not known(n2, p) else abs(r2) * math.hypot(n2.err / n2.value, p.err / p.value)
        e1 = None if not known(n1, p) else math.hypot(n1.err / p.value, r1 * p.err / p.value)
        ref2, ref1 = N2_OVER_TAU * p.phi ** 3, N1_OVER_TAU * p.phi ** 3
        rows.append(f"φ {formatting.phi(p.phi)} μc {formatting.parameter(p.mu)}: N2/σ = {r2:.3f}"
                    + ("" if e2 is None else f" ± {e2:.3f}") + f" (Dai 2013: {ref2:.3f}); N1/σ = {r1:.3f}"
                    + ("" if e1 is None else f" ± {e1:.3f}") + f" (Dai 2013: {ref1:.3f})")
        if e2 is None or e1 is None:
            verdicts.append(UNDECIDED)
            continue
        ranges = []
        if p.phi <= 0.45 + 1e-9:
            ranges.append((2 * ref2, 0.5 * ref2))   # Dai et al., a factor 2 either way
        if 0.4 - 1e-9 <= p.phi <= 0.5 + 1e-9:
            ranges.append((-0.2, -0.1))             # Couturier et al., Dbouk et al.
        if not ranges:
            verdicts.append(UNDECIDED)
            rows.append(f"φ {formatting.phi(p.phi)}: no published N2 measurement at this φ")
            continue
        ok2 = r2 < -2 * e2 and any(lo - 2 * e2 <= r2 <= hi + 2 * e2 for lo, hi in ranges)
        ok1 = abs(r1 - ref1) <= 0.1 + 2 * e1 and abs(r1) < abs(r2) + 2 * math.hypot(e1, e2)
        verdicts.append(PASS if ok2 and ok1 else FAIL)
    return Check(
        "ss-normal-stresses", "literature",
        "Steady shear: N2 negative with N2/σ ≈ −4.4 φ³ (−0.28 at φ = 0.4), N1 small "
        "(N1/σ ≈ −0.8 φ³, |N1| < |N2|).",
        "Dai, Bertevas, Qi & Tanner 2013 (agreeing with Zarraga, Hill & Leighton 2000 over "
        "φ 0.3-0.45; verified in its abstract); Couturier et al. 2011, Dbouk et al. 2013 (N2/σ "
        "−0.1 to −0.2 at φ 0.4-0.5, quoted, not verified). No N2/σ of simulations of this model "
        "class (lubrication + frictional contact) was found to compare with: a FAIL here does not "
        "tell a model-class difference from a shearfarm one (see Sources: Seto 2018)",
        "; ".join(rows) or "no SS runs at φ ≥ 0.25",
        "N2/σ negative by 2σ and inside a published range (±2σ): within a factor 2 of −4.4 φ³ "
        "(Dai; φ ≤ 0.45) or −0.2 to −0.1 (Couturier, Dbouk; φ 0.4-0.5): the experiments differ "
        "by that much; no published range at a φ: UNDECIDED. N1/σ within "
        "0.1 of −0.8 φ³ (Dai et al.: N1 scatters more) and smaller than |N2/σ|. The fits hold "
        "for φ ≤ 0.45; above, an extrapolation.",
        combine(verdicts),
        "SS at φ 0.4-0.5 with N1, N2 and η errors (quick runs at N = 50 may already decide it).",
        "ss_normal_stresses")


def check_resistances(data):
    if not data.res:
        return Check("resistances", "literature", "Two-sphere resistances against Jeffrey & Onishi.",
                     "Jeffrey & Onishi 1984", "validation_resistance table missing", "—", UNDECIDED,
                     "run `shearfarm validate`, which tabulates the model's resistances", "resistances")
    rows, verdicts = [], []
    groups = {}
    for r in data.res:
        groups.setdefault((r["function"], r["ratio"]), []).append(r)
    for (fn, lam), vals in sorted(groups.items()):
        vals.sort(key=lambda r: r["xi"])
        xi = np.array([r["xi"] for r in vals])
        model = np.array([r["value"] for r in vals])
        sing = np.array([jo_singular(fn, lam, x) for x in xi])
        # Least squares model = a/xi + b ln(1/xi) + c: the model's own coefficients.
        A = np.column_stack([1 / xi, np.log(1 / xi), np.ones_like(xi)])
        coef = np.linalg.lstsq(A, model, rcond=None)[0]
        dev = float(np.max(np.abs(model - sing) / np.abs(sing)))
        verdicts.append(PASS if dev < 1e-9 else FAIL)
        const = JO_CONSTANT_EQUAL.get(fn) if lam == 1 else None
        line = (f"{fn} λ = {lam:g}: model = {coef[0]:.6g}/ξ {coef[1]:+.6g} ln(1/ξ) {coef[2]:+.1e}, "
                f"largest relative difference from J&O's singular terms {dev:.1e}")
        if const is not None:
            for x0 in (1e-3, 1e-2):
                s = jo_singular(fn, lam, x0)
                line += f"; at ξ = {x0:g} the exact function is higher by {const:.4f} ({100 * const / (s + const):.1f}%)"
        rows.append(line)
    return Check(
        "resistances", "literature",
        "The model's two-sphere lubrication resistances (engine/forces.hpp) are the singular terms "
        "of Jeffrey & Onishi's exact functions: the difference from the exact functions is their "
        "O(1) constant (plus O(ξ ln ξ)), e.g. X11A = 1/(4ξ) + 9/40 ln(1/ξ) + 0.995 for equal spheres.",
        "Jeffrey & Onishi 1984 (coefficients also in LF_DEM)",
        "; ".join(rows),
        "Singular coefficients equal to J&O's to 1e-9 relative over ξ = 1e-5-0.1 (the model "
        "evaluates closed forms, so only rounding separates them), with no O(1) term in the "
        "model; the omitted O(1) constant is then the whole difference, reported at ξ = 1e-3 "
        "(h_in) and 1e-2.",
        combine(verdicts), "", "resistances")


def check_dilute(data):
    rows, v_e, v_b = [], [], []
    for p in sorted((q for q in data.eta if q.series == "ss" and q.has_value and q.phi <= 0.1),
                    key=lambda q: q.phi):
        ein = 1 + 2.5 * p.phi
        c2 = (p.value - ein) / p.phi ** 2
        line = f"φ {formatting.phi(p.phi)}: η_r {m(p)} (Einstein {ein:.4f})"
        if p.err is None:
            v_e.append(UNDECIDED)
            v_b.append(UNDECIDED)
        else:
            ec2 = p.err / p.phi ** 2
            line += f"; (η_r − 1 − 2.5φ)/φ² = {c2:.2f} ± {ec2:.2f}"
            v_e.append(PASS if abs(p.value - ein) <= BATCHELOR_STRAIN * p.phi ** 2 + 2 * p.err else FAIL)
            v_b.append(PASS if -2 * ec2 <= c2 <= BATCHELOR_STRAIN + 2 * ec2 else FAIL)
        rows.append(line)
    return Check(
        "dilute", "literature",
        "Dilute limit: η_r = 1 + 2.5 φ (Einstein) plus an O(φ²) pair term; Batchelor & Green's "
        "coefficient is 7.6 in pure straining, and in simple shear (this test) undetermined by "
        "hydrodynamics alone (5.2 for an assumed closed-orbit distribution). The model keeps no "
        "far-field hydrodynamics: its 2.5 φ is imposed in the stress (single-particle stresslet), "
        "so Einstein's term is reproduced by construction and only near-field lubrication "
        "(h < h_out = 0.2) and contacts add to it: its φ² coefficient is expected between 0 and "
        "Batchelor's.",
        "Einstein 1906/1911; Batchelor & Green 1972; Batchelor 1977",
        "; ".join(rows) or "no SS runs at φ ≤ 0.1",
        "Einstein: |η_r − 1 − 2.5φ| ≤ 7.6 φ² + 2σ (Batchelor's whole pair term). Pair term: "
        "0 ≤ (η_r − 1 − 2.5φ)/φ² ≤ 7.6 within 2σ (pair forces only add dissipation; the model "
        "keeps a part of Batchelor & Green's pair interactions). Verdicts: Einstein "
        + combine(v_e) + ", pair term " + combine(v_b) + ".",
        combine(v_e + v_b),
        "SS at φ ≤ 0.1 with η errors.",
        "dilute")
