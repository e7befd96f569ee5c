"""Numbers as readers expect them: value ± error, rounded to the error's two significant digits."""
import math

UNKNOWN_ERROR = "error unknown"


def csv_number(x):
    """Full precision for machines: the shortest text that reads back as the same double."""
    if x is None:
        return ""
    if isinstance(x, bool):
        return str(int(x))
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        return repr(x) if math.isfinite(x) else ""
    return str(x)


def parameter(x):
    """A grid parameter (mu, gamma0) as the paper writes it: 0 -> '0.0', 0.05 -> '0.05', 10 -> '10.0'."""
    if x is None:
        return ""
    text = f"{x:g}"
    return text + ".0" if "." not in text and "e" not in text else text


def phi(x):
    """A volume fraction as the paper writes it: 0.4 -> '0.40', 0.55 -> '0.55'."""
    if x is None:
        return ""
    return f"{x:.2f}" if math.isclose(round(x, 2), x, abs_tol=1e-12) else f"{x:g}"


def _exponent(x):
    return math.floor(math.log10(abs(x))) if x != 0 else 0


def _plain_range(x):
    return x == 0 or 1e-3 <= abs(x) < 1e5


def value(x, digits=4):
    """A value without an error, to `digits` significant digits."""
    if isinstance(x, int) and not isinstance(x, bool):
        return str(x)
    if x is None or not math.isfinite(x):
        return ""
    if _plain_range(x):
        text = f"{x:.{digits}g}"
        return text if "e" not in text else f"{x:.{max(0, digits - 1 - _exponent(x))}f}"
    return f"{x:.{digits - 1}e}"


def _rounded_pair(v, err):
    """(value text, error text, exponent or None) rounded to two significant digits of err."""
    if _plain_range(v) and (err == 0 or err >= 1e-6):
        decimals = 1 - _exponent(err) if err > 0 else max(0, 3 - _exponent(v))
        if decimals < 0:   # error of 10 or more: round the value to the same place
            return f"{round(v, decimals):.0f}", f"{round(err, decimals):.0f}", None
        return f"{v:.{decimals}f}", f"{err:.{decimals}f}", None
    e = _exponent(v)
    scale = 10.0 ** e
    decimals = max(0, 1 - (_exponent(err) - e)) if err > 0 else 3
    decimals = min(decimals, 6)
    return f"{v / scale:.{decimals}f}", f"{err / scale:.{decimals}f}", e


def measured_text(v, err, has_error_column=True):
    """'12.3 ± 0.4', '(1.23 ± 0.05)e-05', '12.34 (error unknown)'."""
    if v is None or not math.isfinite(v):
        return ""
    if not has_error_column:
        return value(v)
    if err is None or not math.isfinite(err):
        return f"{value(v)} ({UNKNOWN_ERROR})"
    a, b, e = _rounded_pair(v, err)
    return f"{a} ± {b}" if e is None else f"({a} ± {b})e{e:+03d}"


def value_tex(x, digits=4):
    """A value without an error in LaTeX math: $1.230\times10^{-5}$."""
    text = value(x, digits)
    if not text:
        return ""
    if "e" in text:
        m, e = text.split("e")
        text = rf"{m}\times10^{{{int(e)}}}"
    return f"${text}$"


def measured_tex(v, err, has_error_column=True):
    if v is None or not math.isfinite(v):
        return ""
    if not has_error_column or err is None or not math.isfinite(err):
        return value_tex(v) + ("" if not has_error_column else r"\textsuperscript{?}")
    a, b, e = _rounded_pair(v, err)
    return f"${a} \\pm {b}$" if e is None else f"$({a} \\pm {b})\\times10^{{{e}}}$"


_TEX_SPECIAL = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#",
                "_": r"\_", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}",
                "^": r"\textasciicircum{}"}
# Text in the tables uses the paper's symbols; pdflatex needs them as math.
_TEX_UNICODE = {"η": r"$\eta$", "γ": r"$\gamma$", "φ": r"$\phi$", "μ": r"$\mu$",
                "α": r"$\alpha$", "θ": r"$\theta$", "π": r"$\pi$", "Σ": r"$\Sigma$",
                "Δ": r"$\Delta$", "±": r"$\pm$", "∝": r"$\propto$", "≤": r"$\le$",
                "≥": r"$\ge$", "×": r"$\times$", "²": r"$^2$", "−": "-", "—": "---",
                "–": "--", "“": "``", "”": "''", "’": "'", "·": r"$\cdot$", "\u0307": ""}


def tex_escape(text):
    """Plain text for a LaTeX cell or caption: specials escaped, the paper's symbols as math."""
    text = str(text).replace("γ̇", "\x00")   # gamma with a combining dot: the shear rate
    out = "".join(_TEX_SPECIAL.get(c, _TEX_UNICODE.get(c, c)) for c in text)
    out = out.replace("\x00", r"$\dot\gamma$")
    return out.replace("$$", "")   # adjacent symbols: one math run


def markdown_escape(text):
    """One table cell: no line breaks, and pipes escaped so the column count holds."""
    return " ".join(str(text).split()).replace("|", "\\|")
