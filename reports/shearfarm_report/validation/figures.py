"""The validation's figures (PNG and SVG, figures/style.py), each named by the checks that show
it; a figure without data to draw is left out."""
import math

import numpy as np

from .. import formatting, pine
from ..figures import style
from .common import MEAN_RATE_FACTOR, Data, per_mean_rate
from .sources import (BATCHELOR_SHEAR, BATCHELOR_STRAIN, JO_CONSTANT_EQUAL, N1_OVER_TAU,
                      N2_OVER_TAU, jo_singular, law_values)


def _errorbar(ax, pts, **kw):
    pts = [p for p in pts if p.has_value]
    if not pts:
        return
    x = [p.gamma0 if p.gamma0 is not None else p.phi for p in pts]
    ax.errorbar(x, [p.value for p in pts], yerr=[p.err or 0 for p in pts], capsize=2, **kw)


def figures(data, out):
    """Draws every figure the data supports into `out`: {name: PNG path}."""
    keys = sorted({k for s in ("os", "rs", "rrs") for k in data.curves(s)})
    ss = [p for p in data.eta if p.series == "ss" and p.has_value]
    # In this order, as the checks name them; a None (no data) is left out.
    drawn = {
        "viscosity": _panels(data, out, keys, data.eta, r"$\eta_r^*$", "viscosity",
                             "Complex viscosity against γ0 (paper Fig. f:comp_viscosities_OS_RS)"),
        "normal_stresses": _panels(data, out, keys, data.n2, r"$N_2/(\eta_0\dot\gamma)$", "normal_stresses",
                                   "N2 against γ0, OS per mean rate (×π/2), SS dotted "
                                   "(paper Figs. f:stress_diff_*)", per_rate=True),
        "normal_stresses_n1": _panels(data, out, keys, data.n1, r"$N_1/(\eta_0\dot\gamma_0)$",
                                      "normal_stresses_n1", "N1 against γ0, contact part dashed, zero "
                                      "dotted (paper Figs. f:stress_diff_*)", steady=False,
                                      parts=data.n1_c, zero=True),
        "dynamics": _panels(data, out, keys, data.d, r"$D_\mathrm{eff}$", "dynamics",
                            "D_eff against γ0 with Pine et al.'s γ0c (paper Fig. f:deff_amp)",
                            logy=True, steady=False, ref=_pine_band),
        "ss_viscosity": _ss_viscosity(ss, out),
        "ss_normal_stresses": _ss_normal_stresses(data, ss, out),
        "resistances": _resistances(data, out),
        "dilute": _dilute(data, out),
        "pair_distribution": _pair_distribution(data, out),
    }
    return {name: path for name, path in drawn.items() if path is not None}


def panel_series(points, s, phi, mu, per_rate=False):
    """(legend label, points) of one protocol's curve in a panel; with `per_rate`, OS scaled per
    its cycle's mean rate (MEAN_RATE_FACTOR), as the checks compare it with SS."""
    c = [p for p in Data.curve(points, s, phi, mu) if p.has_value]
    if per_rate and s in MEAN_RATE_FACTOR:
        return f"{s.upper()} ×π/2", [per_mean_rate(p, s) for p in c]
    return s.upper(), c


def _panels(data, out, keys, points, ylabel, name, title, logy=False, steady=True, ref=None,
            per_rate=False, parts=None, zero=False):
    """A grid of panels, a row per phi and a column per mu (the paper's layout), each with OS, RS
    and RRS against gamma0 (`per_rate`: see panel_series), their contact `parts` dashed, SS dotted
    if `steady`, zero dotted if `zero`, and `ref(ax, phi)` drawn over it. None without a curve."""
    if not keys:
        return None
    phis = sorted({phi for phi, _ in keys})
    mus = sorted({mu for _, mu in keys})
    fig, axes = style.plt.subplots(len(phis), len(mus), figsize=(3.6 * len(mus), 2.9 * len(phis) + 0.4),
                                   squeeze=False, sharex=True, layout="constrained")
    for i, phi in enumerate(phis):
        for j, mu in enumerate(mus):
            ax = axes[i][j]
            if (phi, mu) not in keys:
                ax.set_visible(False)
                continue
            for s in ("os", "rs", "rrs"):
                label, c = panel_series(points, s, phi, mu, per_rate)
                _errorbar(ax, c, marker=style.PROTOCOL_MARKERS[s], color=style.PROTOCOL_COLOURS[s],
                          label=label)
                if parts is not None:
                    _, cp = panel_series(parts, s, phi, mu, per_rate)
                    _errorbar(ax, cp, color=style.PROTOCOL_COLOURS[s], linestyle="--", linewidth=0.8,
                              label=f"{label} contact" if cp else None)
            if zero:
                ax.axhline(0.0, color="0.6", linestyle=":", linewidth=0.8)
            sp = data.steady(points, phi, mu) if steady else None
            if sp is not None:
                ax.axhline(sp.value, color=style.PROTOCOL_COLOURS["ss"], linestyle=":", label="SS")
            if ref is not None:
                ref(ax, phi)
            ax.set_xscale("log")
            if logy:
                ax.set_yscale("log")
            ax.set_xlabel(r"$\gamma_0$")
            ax.set_ylabel(ylabel)
            ax.set_title(rf"$\phi = {formatting.phi(phi)}$, $\mu_c = {formatting.parameter(mu)}$", fontsize=9)
            ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    return style.save(fig, out, name)


def _finish(fig, ax, out, name, xlabel, ylabel, **legend):
    """Labels and legend of a one-panel figure, then saves it as `name`."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(**legend)
    return style.save(fig, out, name)


def _pine_band(ax, phi):
    g, _, lo, hi = pine.critical_amplitude(phi)
    ax.axvspan(lo, hi, color="0.85", zorder=0, label="Pine γ0c band")
    ax.axvline(g, color="0.5", linestyle="--", zorder=0)


def _ss_viscosity(ss, out):
    """Steady-shear eta_r against phi with the empirical laws; `ss`: the SS points."""
    if not ss:
        return None
    fig, ax = style.plt.subplots(figsize=(5, 3.6))
    phis = np.linspace(0.25, 0.6, 200)
    for mu in sorted({p.mu for p in ss}):
        colour = style.mu_colour(mu)
        pts = [p for p in ss if p.mu == mu and p.phi >= 0.25]
        _errorbar(ax, pts, marker="o", color=colour, linestyle="none",
                  label=rf"SS $\mu_c = {formatting.parameter(mu)}$")
        for name, ls in (("Maron-Pierce", "-"), ("Krieger-Dougherty", "--"), ("Eilers", "-."),
                         ("Boyer μ(J)", ":")):
            ys = [law_values(x, mu).get(name, np.nan) for x in phis]
            if np.isfinite(ys).any():
                ax.plot(phis, ys, color=colour, linestyle=ls, linewidth=0.8,
                        label=f"{name} ({'φJ 0.66' if mu == 0 else 'φJ 0.585'})")
    ax.set_yscale("log")
    ax.set_ylim(1, 2e3)
    return _finish(fig, ax, out, "ss_viscosity", r"$\phi$", r"$\eta_r$ (steady shear)", fontsize=6, ncol=2)


def _ss_normal_stresses(data, ss, out):
    """Steady-shear N1/sigma and N2/sigma against phi with the published fits and band."""
    if not ss:
        return None
    fig, ax = style.plt.subplots(figsize=(5, 3.4))
    for mu in sorted({p.mu for p in ss}):
        for col, mk in ((data.n1, "s"), (data.n2, "o")):
            pts = []
            for p in ss:
                n = data.steady(col, p.phi, p.mu)
                if p.mu == mu and n is not None and p.phi >= 0.25:
                    pts.append((p.phi, n.value / p.value))
            if pts:
                ax.plot(*zip(*pts), marker=mk, linestyle="none", color=style.mu_colour(mu),
                        label=rf"{'N1' if mk == 's' else 'N2'}/σ, $\mu_c = {formatting.parameter(mu)}$")
    xs = np.linspace(0.1, 0.6, 50)
    ax.plot(xs, N2_OVER_TAU * xs ** 3, "k-", linewidth=0.8, label="N2/τ = −4.4φ³ (Dai 2013)")
    ax.plot(xs, N1_OVER_TAU * xs ** 3, "k--", linewidth=0.8, label="N1/τ = −0.8φ³ (Dai 2013)")
    ax.axhspan(-0.2, -0.1, xmin=0, xmax=1, color="0.9", zorder=0, label="Couturier, Dbouk N2/τ")
    return _finish(fig, ax, out, "ss_normal_stresses", r"$\phi$", r"$N_{1,2}/\sigma$", fontsize=6)


def _resistances(data, out):
    """The model's two-sphere resistances against xi, one panel per size ratio."""
    if not data.res:
        return None
    fig, axes = style.plt.subplots(1, 2, figsize=(8, 3.2))
    for ax, lam in zip(axes, sorted({r["ratio"] for r in data.res})):
        for fn in ("X11A", "Y11A", "Y11B", "Y11C", "Y12C"):
            vals = sorted((r for r in data.res if r["function"] == fn and r["ratio"] == lam),
                          key=lambda r: r["xi"])
            if not vals:
                continue
            xi = np.array([r["xi"] for r in vals])
            ax.plot(xi, [abs(r["value"]) for r in vals], label=f"|{fn}| model")
            const = JO_CONSTANT_EQUAL.get(fn) if lam == 1 else None
            if const is not None:
                ax.plot(xi, [abs(jo_singular(fn, lam, x) + const) for x in xi], "k:", linewidth=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"$\xi = 2h/(a_1+a_2)$")
        ax.set_title(rf"$\lambda = a_2/a_1 = {lam:g}$ (dotted: J&O with O(1) constant)", fontsize=8)
        ax.legend(fontsize=6)
    return style.save(fig, out, "resistances")


def _dilute(data, out):
    """Steady-shear eta_r at phi <= 0.1 against Einstein and Batchelor & Green."""
    dil = sorted((p for p in data.eta if p.series == "ss" and p.has_value and p.phi <= 0.1),
                 key=lambda p: p.phi)
    if not dil:
        return None
    fig, ax = style.plt.subplots(figsize=(4.5, 3.2))
    _errorbar(ax, dil, marker="o", color="k", linestyle="none", label="SS (model)")
    xs = np.linspace(0, max(p.phi for p in dil) * 1.1, 50)
    ax.plot(xs, 1 + 2.5 * xs, "b-", label="Einstein 1 + 2.5φ")
    ax.plot(xs, 1 + 2.5 * xs + BATCHELOR_STRAIN * xs ** 2, "r--", label="+ 7.6φ² (B&G, straining)")
    ax.plot(xs, 1 + 2.5 * xs + BATCHELOR_SHEAR * xs ** 2, "g:", label="+ 5.2φ² (shear estimate)")
    return _finish(fig, ax, out, "dilute", r"$\phi$", r"$\eta_r$", fontsize=7)


def _pair_distribution(data, out):
    """The near-contact angular profile of g at phi = 0.40, mu = 0, per OS and RS run."""
    if not data.gofr:
        return None
    by_run = {}
    for g in data.gofr:
        by_run.setdefault(g["run_key"], []).append(g)
    runs = {r["run_key"]: r for r in data.rows}
    sel = [(runs[k], v) for k, v in by_run.items() if runs[k]["protocol"] in ("os", "rs")
           and abs(runs[k]["phi"] - 0.4) < 1e-9 and runs[k]["mu"] == 0]
    if not sel:
        return None
    fig, ax = style.plt.subplots(figsize=(5, 3.4))
    for r, v in sorted(sel, key=lambda rv: (rv[0]["protocol"], rv[0]["gamma0"])):
        near = [g for g in v if g["h_hi"] <= 0.1 + 1e-12 and g["g"] is not None]
        prof = {}
        for g in near:
            prof.setdefault((g["theta_lo"] + g["theta_hi"]) / 2, []).append(g["g"])
        th = sorted(prof)
        ax.plot(th, [np.mean(prof[t]) for t in th],
                linestyle="-" if r["protocol"] == "os" else "--",
                label=f"{r['protocol'].upper()} γ0 = {formatting.parameter(r['gamma0'])}")
    for t in (3 * math.pi / 4, 7 * math.pi / 4):
        ax.axvline(t, color="0.6", linestyle=":")
    return _finish(fig, ax, out, "pair_distribution", r"$\theta$ (compression axes dotted)",
                   r"$g(h < 0.1, \theta)$", fontsize=6)
