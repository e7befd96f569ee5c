"""The paper's plotting conventions: colour by friction (black 0, red 0.2, blue 0.5), marker by
protocol (OS circles, RS stars, SS dotted lines), log gamma0 axes; and how gaps are drawn."""
import math

import matplotlib

matplotlib.use("Agg")   # files only; no display on a compute node
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import FuncFormatter, NullFormatter  # noqa: E402
from matplotlib.transforms import blended_transform_factory  # noqa: E402

from .. import formatting  # noqa: E402

MU_COLOURS = {0.0: "black", 0.2: "red", 0.5: "blue"}
EXTRA_COLOURS = ("tab:orange", "tab:purple", "tab:brown", "tab:cyan", "tab:olive", "tab:pink")
PROTOCOL_MARKERS = {"os": "o", "rs": "*", "rrs": "^"}
EXTRA_MARKERS = ("v", "s", "D", "P", "X")
# In the OS/RS/RRS comparison the paper colours by protocol instead.
PROTOCOL_COLOURS = {"os": "black", "rs": "red", "rrs": "blue", "ss": "tab:green"}
MU_LINESTYLES = ("-", "--", "-.", ":")

GAMMA0 = r"$\gamma_0$"
STRAIN = r"$\gamma_t$"
MSD = r"$\langle(\Delta r/d)^2\rangle$"
GAP_MARKER = dict(marker="x", color="0.55", markersize=6, linestyle="none", clip_on=False)

plt.rcParams.update({"figure.dpi": 100, "savefig.dpi": 150, "font.size": 10,
                     "axes.titlesize": 10, "legend.fontsize": 8, "legend.frameon": False,
                     "svg.fonttype": "none"})


def mu_colour(mu, _seen={}):
    for known, colour in MU_COLOURS.items():
        if math.isclose(mu, known, abs_tol=1e-9):
            return colour
    return _seen.setdefault(round(mu, 9), EXTRA_COLOURS[len(_seen) % len(EXTRA_COLOURS)])


def protocol_marker(series, _seen={}):
    if series in PROTOCOL_MARKERS:
        return PROTOCOL_MARKERS[series]
    return _seen.setdefault(series, EXTRA_MARKERS[len(_seen) % len(EXTRA_MARKERS)])


def protocol_colour(series, _seen={}):
    if series in PROTOCOL_COLOURS:
        return PROTOCOL_COLOURS[series]
    return _seen.setdefault(series, EXTRA_COLOURS[len(_seen) % len(EXTRA_COLOURS)])


def marker_size(marker):
    return 9 if marker == "*" else 5.5


def phi_title(phi):
    return rf"$\phi = {formatting.phi(phi)}$"


def mu_label(mu):
    return rf"$\mu_c = {formatting.parameter(mu)}$"


def plot_curve(ax, curve, colour, marker, label=None, line="-", log_y=False, fill=True):
    """One (protocol, phi, mu) curve against gamma0, with error bars where the error is known.

    Grid points without a value become NaN, so the line breaks there: a gap, never a bridge.
    Returns (n points without a value, n points with unknown error)."""
    xs, ys, es = [], [], []
    for p in curve:
        usable = p.has_value and not (log_y and p.value <= 0)
        xs.append(p.gamma0)
        ys.append(p.value if usable else math.nan)
        es.append(p.err if usable and p.err is not None else math.nan)
    ax.plot(xs, ys, linestyle=line, color=colour, marker=marker, markersize=marker_size(marker),
            markerfacecolor=colour if fill else "none", label=label, linewidth=1.2)
    known = [(x, y, e) for x, y, e in zip(xs, ys, es) if math.isfinite(y) and math.isfinite(e)]
    if known:
        x, y, e = zip(*known)
        if log_y:   # a bar reaching below zero cannot be drawn on a log axis: clip it
            lower = [min(ei, yi * 0.999) for yi, ei in zip(y, e)]
            ax.errorbar(x, y, yerr=[lower, e], fmt="none", ecolor=colour, elinewidth=0.9, capsize=2)
        else:
            ax.errorbar(x, y, yerr=e, fmt="none", ecolor=colour, elinewidth=0.9, capsize=2)
    unknown = [(x, y) for x, y, e in zip(xs, ys, es) if math.isfinite(y) and not math.isfinite(e)]
    for x, y in unknown:
        ax.annotate("?", (x, y), textcoords="offset points", xytext=(4, 3), fontsize=7,
                    color=colour)
    missing = [p.gamma0 for p, y in zip(curve, ys) if not math.isfinite(y)]
    mark_gaps(ax, missing, colour)
    return len(missing), len(unknown)


def mark_gaps(ax, gamma0s, colour=None):
    """Crosses on the x axis, in the curve's colour, where a grid point has no value (failed,
    unfinished or NULL): the reader sees which curve has a hole and where."""
    if gamma0s:
        trans = blended_transform_factory(ax.transData, ax.transAxes)
        marker = dict(GAP_MARKER, color=colour or GAP_MARKER["color"])
        ax.plot(gamma0s, [0.0] * len(gamma0s), transform=trans, **marker)


def steady_line(ax, point, colour):
    """The SS value as a dotted horizontal line (paper Fig. viscosity), with its error band."""
    if point is None or not point.has_value:
        return False
    ax.axhline(point.value, linestyle=":", color=colour, linewidth=1.3)
    if point.err is not None:
        ax.axhspan(point.value - point.err, point.value + point.err, color=colour, alpha=0.08,
                   linewidth=0)
    return True


def legend_handles(mus=(), series=(), steady=False, gaps=False, unknown=False):
    handles = [Line2D([], [], color=mu_colour(m), linewidth=1.5, label=mu_label(m)) for m in mus]
    handles += [Line2D([], [], color="0.3", marker=protocol_marker(s), linestyle="none",
                       markersize=marker_size(protocol_marker(s)), label=name)
                for s, name in series]
    if steady:
        handles.append(Line2D([], [], color="0.3", linestyle=":", linewidth=1.3, label="SS"))
    if gaps:
        handles.append(Line2D([], [], label="no value (failed / unfinished)", **GAP_MARKER))
    if unknown:
        handles.append(Line2D([], [], color="0.3", marker="$?$", linestyle="none",
                              label="error unknown (no bar)"))
    return handles


def panel_grid(nrows, ncols, width=3.6, height=3.0, **kw):
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols + 0.6, height * nrows + 0.6),
                             squeeze=False, **kw)
    return fig, axes


PLAIN = FuncFormatter(lambda v, _: f"{v:g}")


def _mantissa(v):
    return round(v / 10 ** math.floor(math.log10(v) + 1e-9), 6) if v > 0 else 0


# Minor ticks labelled at 2 and 5 only: enough numbers to read a value, not a crowd.
SOME_MINOR = FuncFormatter(lambda v, _: f"{v:g}" if _mantissa(v) in (2.0, 5.0) else "")


def plain_log_ticks(ax, which="y"):
    """0.1, 1, 10 rather than 10^-1 on a log axis of up to four decades; on an axis of less than
    two decades label some minor ticks too (else it may show one number or none)."""
    lo, hi = ax.get_ylim() if which == "y" else ax.get_xlim()   # get_*lim applies autoscaling
    axis = ax.yaxis if which == "y" else ax.xaxis
    if lo <= 0 or hi <= 0:
        return
    span = math.log10(hi / lo)
    if span > 4:
        return
    axis.set_major_formatter(PLAIN)
    axis.set_minor_formatter(PLAIN if span < 0.7 else SOME_MINOR if span < 2 else NullFormatter())


def log_gamma0_axis(ax, label=True):
    # A panel without data keeps its scale (a log axis of nothing cannot be drawn); panels
    # sharing x with it get the log scale from their neighbours.
    x0, x1 = ax.dataLim.x0, ax.dataLim.x1
    if math.isfinite(x0) and math.isfinite(x1) and x0 > 0:
        ax.set_xscale("log")
        plain_log_ticks(ax, "x")
    if label:
        ax.set_xlabel(GAMMA0)
    ax.grid(True, which="major", alpha=0.25, linewidth=0.6)


def log_y(ax):
    """Log y axis when the panel holds positive data; otherwise say so in the panel (a log
    axis of nothing, or of zeros, cannot be drawn)."""
    y0, y1 = ax.dataLim.y0, ax.dataLim.y1
    if math.isfinite(y0) and math.isfinite(y1) and y0 > 0:
        ax.set_yscale("log")
        plain_log_ticks(ax)
        return True
    empty_panel(ax, "no positive values")
    return False


def empty_panel(ax, text="no runs"):
    """A panel the grid has no data for stays, visibly empty, rather than silently vanishing."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="0.5",
            fontsize=9, style="italic")


def paper_columns(series):
    """The protocol columns of the paper's grid figures: OS and RS (RRS has its own figure);
    any other periodic series only when neither was swept."""
    periodic = [s for s in series if s != "ss"]
    chosen = [s for s in ("os", "rs") if s in periodic]
    return chosen or periodic


def zero_line(ax):
    """The paper's yellow dashed zero line on normal-stress panels."""
    ax.axhline(0.0, color="gold", linestyle="--", linewidth=1.2, zorder=0)


def save(fig, directory, name):
    """PNG (for the index) and SVG (vector, for the paper); returns the PNG path."""
    directory.mkdir(parents=True, exist_ok=True)
    png = directory / f"{name}.png"
    fig.savefig(png, bbox_inches="tight")
    fig.savefig(directory / f"{name}.svg", bbox_inches="tight")
    plt.close(fig)
    return png
