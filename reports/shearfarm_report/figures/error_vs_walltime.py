"""Relative standard error of the running eta* against run wall time, log-log, one line per run
coloured by protocol, with the fitted common exponent and the 1/sqrt(t) expectation."""
import numpy as np

from .. import cost, formatting, protocols
from . import style
from .common import Drawing

NAME = QUERY = "error_vs_walltime"
TITLE = "Error against wall time: relative standard error of η* while each run proceeds"
PAPER = "none (cost study; error against run time is a first-class output, DESIGN §3)"


def draw(rows):
    runs = cost._runs(rows)
    if not runs:
        return Drawing(reason="no cycles with a known running error of η*")
    fig, axes = style.panel_grid(1, 1, 5.2, 4.0)
    ax = axes[0][0]
    for key, (protocol, x, y) in runs.items():
        ax.plot(np.exp(x), np.exp(y), color=style.protocol_colour(protocol), alpha=0.35,
                linewidth=0.8)
    x_all = np.concatenate([x for _, x, _ in runs.values()])
    y_all = np.concatenate([y for _, _, y in runs.values()])
    xs = np.exp(np.linspace(x_all.min(), x_all.max(), 50))
    anchor_x, anchor_y = np.exp(np.median(x_all)), np.exp(np.median(y_all))
    b, se, _ = cost.fit_exponent(runs)
    ax.plot(xs, anchor_y * (xs / anchor_x) ** cost.EXPECTED_EXPONENT, color="0.2",
            linestyle="--", linewidth=1.3, label=r"$\propto t^{-1/2}$")
    if b is not None:
        ax.plot(xs, anchor_y * (xs / anchor_x) ** b, color="tab:purple", linewidth=1.8,
                label=f"fit: b = {formatting.measured_text(b, se)}")
    for p in sorted({p for p, _, _ in runs.values()}, key=protocols.sort_key):
        ax.plot([], [], color=style.protocol_colour(p), label=protocols.NAMES[p])
    ax.set_xscale("log")
    ax.set_yscale("log")
    style.plain_log_ticks(ax, "x")
    style.plain_log_ticks(ax, "y")
    ax.set_xlabel("wall time $t$ [s]")
    ax.set_ylabel(r"relative standard error of $\eta_r^*$")
    ax.grid(True, which="major", alpha=0.25, linewidth=0.6)
    ax.legend()
    fig.tight_layout()
    return Drawing(fig, [f"{len(runs)} runs; one line per run; b: common slope of log rel_err "
                         "against log wall time with one intercept per run."])
