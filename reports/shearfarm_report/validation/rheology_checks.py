"""Checks of the paper's rheology claims (§3.1): the viscosity minimum gamma_0,m, its trends with
phi and protocol, the large-amplitude limit and the normal stress differences."""
import math

from .. import formatting
from .common import (FAIL, MEAN_RATE_FACTOR, PASS, UNDECIDED, Check, combine, gm_estimates, gm_text,
                     known, m, per_mean_rate, resolved, sigma_above)
from .sources import PAPER


def check_os_minimum(data):
    e = gm_estimates(data, "os")
    rows, verdicts = [], []
    for (phi, mu), est in sorted(e.items()):
        if abs(phi - 0.40) > 1e-9:
            continue
        c = data.curve(data.eta, "os", phi, mu)
        pts = [p for p in c if p.has_value]
        at = est["at"]
        dip = None
        if at is not None and len(pts) >= 3:
            dip = min(sigma_above(pts[0], at) or -math.inf, sigma_above(pts[-1], at) or -math.inf)
        rows.append(f"μc = {formatting.parameter(mu)}: γ0,m = {gm_text(est)}; lowest η* "
                    f"{m(at)}; minimum below both ends by {'—' if dip in (None, -math.inf) else f'{dip:.1f}σ'}")
        if not resolved(est) or dip in (None, -math.inf):
            verdicts.append(UNDECIDED)
        elif dip < 2:
            verdicts.append(UNDECIDED if dip > -2 else FAIL)
        elif 0.5 <= est["gamma_0m"] <= 2.0:
            verdicts.append(PASS)
        elif est["high"] < 0.5 or est["low"] > 2.0:
            verdicts.append(FAIL)
        else:
            verdicts.append(UNDECIDED)
    mus = {mu for (phi, mu) in e if abs(phi - 0.40) < 1e-9}
    verdict = combine(verdicts) if verdicts else UNDECIDED
    if verdict == PASS and len(mus) < 3:
        verdict = UNDECIDED
    return Check(
        "os-minimum", "paper",
        "OS at φ = 0.40: η_r* is non-monotonic in γ0, with its minimum γ0,m ≈ 1 for every μc "
        "(0, 0.2, 0.5).",
        f"{PAPER} §3.1 (Fig. f:comp_viscosities_OS_RS); Bricker & Butler 2006 experiments",
        "; ".join(rows) or "no OS curve at φ = 0.40",
        "γ0,m (parabola vertex in log γ0 through the lowest point and its neighbours, 68% "
        "interval from resampling η* within its errors, ± a quarter grid step for the "
        "parabola's own error) within a factor 2 of 1, i.e. within one "
        "or two steps of the paper's log grid (ratio 1.62); the interior minimum at least 2σ "
        "below both ends of the curve (non-monotonic, not noise). All three μc needed.",
        verdict,
        "" if verdict != UNDECIDED else
        "OS at φ = 0.40 for μc = 0, 0.2, 0.5 over γ0 0.05-10 (paper grid) with η* errors small "
        "enough that the dip exceeds 2σ (the paper's 300-600 strain units at N = 500).",
        "viscosity")


def narrower_intervals(where, close=()):
    """What decides comparisons of resolved minima: gamma_0,m intervals that overlap at `where`,
    lowest eta* within 2 sigma at `close`."""
    parts = []
    if where:
        parts.append("narrower γ0,m intervals where they overlap (" + "; ".join(where) + "): runs at "
                     "γ0 between the grid's steps (ratio 1.62) around both minima, or more seeds per point")
    if close:
        parts.append("smaller η* errors where the lowest η* are within 2σ (" + "; ".join(close)
                     + "): longer runs or more seeds")
    return "; ".join(parts) + "."


def check_rs_vs_os(data):
    eo, er = gm_estimates(data, "os"), gm_estimates(data, "rs")
    rows, verdicts, unresolved, overlap, close = [], [], False, [], []
    for key in sorted(set(eo) & set(er)):
        o, r = eo[key], er[key]
        phi, mu = key
        where = f"φ = {formatting.phi(phi)}, μc = {formatting.parameter(mu)}"
        if not (resolved(o) and resolved(r)):
            rows.append(f"{where}: OS {gm_text(o)}, RS {gm_text(r)}")
            verdicts.append(UNDECIDED)
            unresolved = True
            continue
        smaller = PASS if r["high"] < o["low"] else FAIL if r["low"] > o["high"] else UNDECIDED
        if smaller == UNDECIDED:
            overlap.append(where)
        s = sigma_above(r["at"], o["at"])
        higher = UNDECIDED if s is None else PASS if s > 2 else FAIL if s < -2 else UNDECIDED
        if higher == UNDECIDED:
            close.append(where)
        rows.append(f"{where}: γ0,m OS {gm_text(o)}, "
                    f"RS {gm_text(r)} ({smaller}); η*min OS {m(o['at'])}, RS {m(r['at'])} ({higher})")
        verdicts += [smaller, higher]
    return Check(
        "rs-minimum", "paper",
        "RS has its minimum at a smaller γ0 and a higher η* than OS (every φ, μc).",
        f"{PAPER} §3.1",
        "; ".join(rows) or "no (φ, μc) with both OS and RS curves",
        "RS's 68% interval of γ0,m entirely below OS's; RS's lowest η* above OS's by more than "
        "2σ. Overlapping intervals are UNDECIDED.",
        combine(verdicts),
        narrower_intervals(overlap, close) if (overlap or close) and not unresolved else
        "bracketed minima with η* errors in OS and RS at the same (φ, μc) (paper grid).",
        "viscosity")


def log_gap(os_est, rs_est):
    """(|ln(gamma_0m^OS / gamma_0m^RS)|, its 68% half-width from the two estimates' intervals)."""
    def half(e):
        return (math.log(e["high"]) - math.log(e["low"])) / 2
    return abs(math.log(os_est["gamma_0m"] / rs_est["gamma_0m"])), math.hypot(half(os_est), half(rs_est))


def approach_verdict(first, last):
    """PASS when the gap (log_gap) at the largest phi is below the one at the smallest with their
    68% intervals apart, FAIL when above with the intervals apart, else UNDECIDED."""
    (g1, s1), (g2, s2) = first, last
    return PASS if g2 + s2 < g1 - s1 else FAIL if g2 - s2 > g1 + s1 else UNDECIDED


def check_gm_trends(data):
    rows, dec, approach, overlap = [], [], [], []
    unresolved = False
    for series in ("os", "rs"):
        e = gm_estimates(data, series)
        unresolved |= not e or not all(resolved(est) for est in e.values())
        for mu in sorted({mu for _, mu in e}):
            ok = [(phi, e[(phi, mu)]) for phi in sorted(p for p, q in e if q == mu)
                  if resolved(e[(phi, mu)])]
            for (p1, a), (p2, b) in zip(ok, ok[1:]):
                v = PASS if b["high"] < a["low"] else FAIL if b["low"] > a["high"] else UNDECIDED
                dec.append(v)
                if v == UNDECIDED:
                    overlap.append(f"{series.upper()} μc = {formatting.parameter(mu)}, φ {formatting.phi(p1)} "
                                   f"and {formatting.phi(p2)}")
                rows.append(f"{series.upper()} μc = {formatting.parameter(mu)}: γ0,m {a['gamma_0m']:.3g} "
                            f"(φ {formatting.phi(p1)}) → {b['gamma_0m']:.3g} (φ {formatting.phi(p2)}): {v}")
    eo, er = gm_estimates(data, "os"), gm_estimates(data, "rs")
    for mu in sorted({mu for _, mu in eo}):
        gaps = [(phi, log_gap(eo[(phi, mu)], er[(phi, mu)]))
                for phi in sorted(p for p, q in eo if q == mu)
                if (phi, mu) in er and resolved(eo[(phi, mu)]) and resolved(er[(phi, mu)])]
        if len(gaps) >= 2:
            v = approach_verdict(gaps[0][1], gaps[-1][1])
            approach.append(v)
            if v == UNDECIDED:
                overlap.append(f"the OS-RS gap at μc = {formatting.parameter(mu)}")
            rows.append(f"μc = {formatting.parameter(mu)}: |ln(γ0,m OS/RS)| "
                        + " → ".join(f"{g:.2f} ± {sg:.2f} (φ {formatting.phi(p)})" for p, (g, sg) in gaps)
                        + f": {v}")
    verdict = combine(dec + approach) if dec and approach else UNDECIDED
    return Check(
        "gm-trends", "paper",
        "γ0,m decreases with φ, and the protocols' γ0,m approach each other as φ grows.",
        f"{PAPER} §3.1",
        "; ".join(rows) or "fewer than two φ with a resolved γ0,m per protocol and μc",
        "Decrease: the 68% intervals at consecutive φ do not overlap, in the right order. "
        "Approach: |ln(γ0,m^OS/γ0,m^RS)| smaller at the largest φ than at the smallest, their "
        "68% intervals (from the two γ0,m intervals) apart; overlapping intervals are UNDECIDED.",
        verdict,
        "" if verdict != UNDECIDED else narrower_intervals(overlap) if overlap and not unresolved else
        "resolved γ0,m at φ = 0.40, 0.50, 0.55 for OS and RS (paper grid).",
        "viscosity")


def check_large_amplitude(data):
    rows, verdicts = [], []
    for series in ("os", "rs"):
        for (phi, mu), c in sorted(data.curves(series).items()):
            ss = data.steady(data.eta, phi, mu)
            pts = [p for p in c if p.has_value]
            if not pts or ss is None:
                continue
            top = pts[-1]
            ratio = top.value / ss.value
            line = (f"{series.upper()} φ {formatting.phi(phi)} μc {formatting.parameter(mu)}: "
                    f"η*(γ0 = {formatting.parameter(top.gamma0)}) {m(top)} / SS {m(ss)} = {ratio:.3f}")
            if top.gamma0 < 5:
                verdicts.append(UNDECIDED)
                line += " (γ0 < 5: not large)"
            elif not known(top, ss):
                verdicts.append(UNDECIDED)
            else:
                err = ratio * math.hypot(top.err / top.value, ss.err / ss.value)
                dev = abs(ratio - 1)
                verdicts.append(PASS if dev <= 0.2 + 2 * err else FAIL)
                line += f" ± {err:.3f}"
            rows.append(line)
    return Check(
        "large-amplitude", "paper",
        "At large γ0, η_r* tends to the steady-shear value in OS and RS.",
        f"{PAPER} §3.1 (dotted SS lines of Fig. f:comp_viscosities_OS_RS)",
        "; ".join(rows) or "no OS/RS curve with an SS reference",
        "At the largest γ0 (≥ 5; the paper's grid ends at 10) the ratio to SS within 20% (+2σ): "
        "each reversal costs a few strain units of transient (Gadala-Maria & Acrivos 1980), a "
        "share of 4γ0 that is still ~10-20% at γ0 = 10.",
        combine(verdicts),
        "OS and RS at γ0 ≥ 5 with η* errors, and the SS reference, at each (φ, μc) (paper grid).",
        "viscosity")


def check_normal_stresses(data):
    rows, onset, sat, n1pos = [], [], [], {}
    for series in ("os", "rs"):
        e = gm_estimates(data, series)
        for (phi, mu), est in sorted(e.items()):
            n2 = [per_mean_rate(p, series) for p in data.curve(data.n2, series, phi, mu) if p.has_value]
            n1 = [p for p in data.curve(data.n1, series, phi, mu) if p.has_value]
            ss2 = data.steady(data.n2, phi, mu)
            label = f"{series.upper()} φ {formatting.phi(phi)} μc {formatting.parameter(mu)}"
            if not resolved(est) or not n2:
                onset.append(UNDECIDED)
                rows.append(f"{label}: γ0,m {gm_text(est)}")
                continue
            g = est["gamma_0m"]
            below = [p for p in n2 if p.gamma0 < g / 2]
            above = [p for p in n2 if p.gamma0 > 2 * g]
            ref = abs(ss2.value) if ss2 is not None else None
            v = []
            for p in below:
                if p.err is None or ref is None:
                    v.append(UNDECIDED)
                else:
                    v.append(PASS if abs(p.value) <= 0.2 * ref + 2 * p.err else FAIL)
            for p in above:
                v.append(UNDECIDED if p.err is None else PASS if p.value < -2 * p.err else
                         FAIL if p.value > 2 * p.err else UNDECIDED)
            onset.append(combine(v) if below and above else UNDECIDED)
            scaled = " per mean rate" if series in MEAN_RATE_FACTOR else ""
            rows.append(f"{label}: γ0,m {g:.3g}; N2{scaled} below γ0,m/2: "
                        + ", ".join(m(p) for p in below) + "; above 2γ0,m: " + ", ".join(m(p) for p in above)
                        + f"; SS N2 {m(ss2)}")
            if ss2 is not None and known(n2[-1], ss2) and n2[-1].gamma0 >= 5:
                r = n2[-1].value / ss2.value
                sat.append(PASS if abs(r - 1) <= 0.3 + 2 * abs(r) * math.hypot(
                    n2[-1].err / n2[-1].value, ss2.err / ss2.value) else FAIL)
                rows.append(f"{label}: N2{scaled}(γ0 = {formatting.parameter(n2[-1].gamma0)})/N2_SS = {r:.2f}")
            else:
                sat.append(UNDECIDED)
            near = min(n1, key=lambda p: abs(math.log(p.gamma0 / g))) if n1 else None
            if near is not None and near.err is not None:
                n1pos[(series, phi, mu)] = near
                # The paper ascribes N1 > 0 there to collisions: the contact part shows them.
                contact = next((p for p in data.curve(data.n1_c, series, phi, mu) if p.gamma0 == near.gamma0), None)
                rows.append(f"{label}: N1 at γ0 = {formatting.parameter(near.gamma0)} (nearest γ0,m) {m(near)} "
                            f"(contact part {m(contact)})")
                # The grid steps by 1.62 in γ0: "near γ0,m" may also read as one step either side.
                window = [p for p in n1 if p.err is not None and abs(math.log(p.gamma0 / g)) <= math.log(2)]
                top = max(window, key=lambda p: p.value) if window else None
                if top is not None and top.gamma0 != near.gamma0:
                    rows.append(f"{label}: largest N1 within a factor 2 of γ0,m {m(top)} at γ0 = "
                                f"{formatting.parameter(top.gamma0)} (not a verdict)")
    v_n1 = [PASS if p.value > 2 * p.err else FAIL if p.value < -2 * p.err else UNDECIDED
            for p in n1pos.values()]
    # "More so with friction": N1 near gamma_0,m at the largest mu against mu = 0.
    v_fr = []
    for (series, phi, mu), p in sorted(n1pos.items()):
        q = n1pos.get((series, phi, 0.0))
        if mu == max(k[2] for k in n1pos if k[:2] == (series, phi)) and mu > 0 and q is not None:
            d = sigma_above(p, q)
            v_fr.append(UNDECIDED if d is None else PASS if d > 2 else FAIL if d < -2 else UNDECIDED)
            rows.append(f"{series.upper()} φ {formatting.phi(phi)}: N1 near γ0,m at μc {formatting.parameter(mu)} "
                        f"{m(p)} against μc 0 {m(q)}")
    verdicts = [combine(onset), combine(sat), combine(v_n1) if v_n1 else UNDECIDED,
                combine(v_fr) if v_fr else UNDECIDED]
    return Check(
        "normal-stresses", "paper",
        "N1 and N2 ≈ 0 below γ0,m and negative above; |N2| grows sharply around γ0,m and saturates "
        "at the SS value; N1 slightly positive near γ0,m (more so with friction).",
        f"{PAPER} §3.1 (Figs. f:stress_diff_rs, f:stress_diff_os)",
        "; ".join(rows) or "no curve with a resolved γ0,m",
        "OS's N2 is taken per the cycle's mean rate, π/2 times the stored value (stored over "
        "η0 γ̇0, while |γ̇| averages 2γ̇0/π in OS: a Stokes response saturates at 2/π of SS as "
        "stored). Below γ0,m/2: |N2| ≤ 20% of |N2_SS| (+2σ); above 2γ0,m: N2 < 0 by 2σ; at γ0 ≥ 5: "
        "N2/N2_SS within 30% (+2σ), the spread of the paper's curves at γ0 = 10; N1 at the γ0 "
        "nearest γ0,m positive by 2σ, and larger at the largest μc than at μc = 0 by 2σ. Verdicts: "
        "onset " + verdicts[0] + ", saturation " + verdicts[1] + ", N1 > 0 " + verdicts[2]
        + ", N1 grows with friction " + verdicts[3] + ".",
        combine(verdicts),
        "resolved γ0,m, N1/N2 errors at γ0 on both sides of it and at γ0 ≥ 5, and SS N2 "
        "(paper grid).",
        ("normal_stresses", "normal_stresses_n1"))
