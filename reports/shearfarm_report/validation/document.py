"""validation.md: provenance, the summary of verdicts, every check in full with its figure, the
gamma_0,m table and the sources."""
from .. import formatting
from . import dynamics_checks as dyn, literature_checks as lit, rheology_checks as rheo
from .common import FAIL, PASS, UNDECIDED, Data, gm_estimates, load, m
from .figures import figures
from .notes import explanation_lines
from .sources import GRIDS, SOURCES


def gm_table(data):
    lines = ["| protocol | φ | μc | γ0,m | 68% interval | lowest η* | method / note |",
             "|---|---|---|---|---|---|---|"]
    for series in ("os", "rs", "rrs"):
        for (phi, mu), e in sorted(gm_estimates(data, series).items()):
            g = "" if e["gamma_0m"] is None else f"{e['gamma_0m']:.3g}"
            band = "" if e["gamma_0m"] is None else f"[{e['low']:.3g}, {e['high']:.3g}]"
            note = "; ".join(filter(None, [e["method"], e["note"]])) or "—"
            lines.append(f"| {series.upper()} | {formatting.phi(phi)} | {formatting.parameter(mu)} | "
                         f"{g} | {band} | {m(e['at'])} | {note} |")
    return lines


# In validation.md's order: the paper's claims (§3.1, then §3.2-3.4), then the literature's.
# Their keys, for --notes, are CHECK_KEYS.
CHECKS = (rheo.check_os_minimum, rheo.check_rs_vs_os, rheo.check_gm_trends, rheo.check_large_amplitude,
          rheo.check_normal_stresses, dyn.check_os_absorbing, dyn.check_os_transition,
          dyn.check_rs_contacts, dyn.check_rs_diffusive, dyn.check_rrs, dyn.check_pair_distribution,
          lit.check_ss_viscosity, lit.check_ss_normal_stresses, lit.check_resistances,
          lit.check_dilute)


CHECK_KEYS = ("os-minimum", "rs-minimum", "gm-trends", "large-amplitude", "normal-stresses",
              "os-absorbing", "os-transition", "rs-contacts", "rs-diffusive", "rrs",
              "pair-distribution", "ss-viscosity", "ss-normal-stresses", "resistances", "dilute")


def build(con, db_path, grid, out, notes=None):
    """validation.md in `out`; `notes`: {check key: explanation} printed under those checks."""
    notes = notes or {}
    rows, gofr, res = load(con, grid)
    data = Data(rows, gofr, res)
    checks = [c(data) for c in CHECKS]
    assert tuple(c.key for c in checks) == CHECK_KEYS
    made = figures(data, out)
    total = len(rows)
    done = sum(r["status"] == "done" for r in rows)
    sweeps = [dict(r) for r in con.execute(
        "SELECT grid_name, git_commit, host, started_at, finished_at, status FROM sweeps "
        "WHERE grid_name IN (%s) ORDER BY sweep_id" % ",".join("?" * len(GRIDS[grid])), GRIDS[grid])]
    models = sorted({r[0] for r in con.execute("SELECT DISTINCT model_version FROM runs")})
    lines = [f"# shearfarm validation ({grid} grid)", "",
             f"Database `{db_path}`: {done} of {total} runs done; N = "
             f"{', '.join(str(n) for n in data.particles) or '—'}; model {', '.join(models) or '—'}.",
             "Sweeps: " + "; ".join(f"{s['grid_name']} {s['status']} (commit {s['git_commit']}, host "
                                    f"{s['host']}, {s['started_at']} – {s['finished_at']})" for s in sweeps)
             if sweeps else "Sweeps: none.", "",
             "Every check: the claim and its source, the measured value (± standard error), the "
             "tolerance and why, and PASS, FAIL or UNDECIDED. UNDECIDED is never a pass: it says "
             "what would decide the check.", "",
             "Where a run's stored standard error is unknown (fewer than 8 batches of its "
             "correlated cycles, docs/statistics.md: an OS run at small γ0 whose cycles are a "
             "small strain each, or one still drifting toward its absorbing state), the checks use "
             "a coarse error, marked \"(coarse)\": half the range of the means of the four "
             "quarters of the run's measured cycles. For independent quarters that is about twice "
             "the standard error; for a drifting series it spans the drift. D_eff has no per-cycle "
             "series and no coarse error.", ""]
    if grid == "quick":
        lines += ["The quick grid runs N = 50 for 40 strain units: it shows signs and orders of "
                  "magnitude (resistances, dilute limit, steady-shear viscosity and normal stresses); "
                  "the checks that need converged curves over γ0 (the paper's 300-600 strain units at "
                  "N = 500) are UNDECIDED with what would decide them (`--grid full`).", ""]
    counts = {v: sum(c.verdict == v for c in checks) for v in (PASS, FAIL, UNDECIDED)}
    unexplained = [c.key for c in checks if c.verdict == FAIL and c.key not in notes]
    lines += ["## Summary", "", f"{counts[PASS]} PASS, {counts[FAIL]} FAIL, {counts[UNDECIDED]} UNDECIDED."
              + (f" Without an explanation: {', '.join(unexplained)}." if unexplained and notes else "")
              + (" Every FAIL is explained under its check." if counts[FAIL] and not unexplained else ""), "",
              "| check | group | claim | verdict |", "|---|---|---|---|"]
    for c in checks:
        lines.append(f"| [{c.key}](#{c.key}) | {c.group} | {formatting.markdown_escape(c.claim[:90])}"
                     f"{'…' if len(c.claim) > 90 else ''} | **{c.verdict}**"
                     f"{' (explained)' if c.key in notes else ''} |")
    lines.append("")
    for group, title in (("paper", "Checks from the paper"), ("literature", "Checks against published results")):
        lines += [f"## {title}", ""]
        for c in (c for c in checks if c.group == group):
            lines += [f'<a id="{c.key}"></a>', f"### {c.key}: **{c.verdict}**", "",
                      f"- **Claim:** {c.claim}", f"- **Source:** {c.source}",
                      "- **Measured:**"]
            lines += [f"  - {part.strip()}" for part in c.measured.split("; ") if part.strip()]
            lines += [f"- **Tolerance:** {c.tolerance}"]
            if c.verdict == UNDECIDED and c.decide:
                lines.append(f"- **What would decide it:** {c.decide}")
            if c.key in notes:
                lines += explanation_lines(notes[c.key])
            names = (c.figure,) if isinstance(c.figure, str) else c.figure
            shown = [n for n in names if n in made]
            if shown:
                lines += [""] + [f"![{n}]({made[n].name})" for n in shown]
            lines.append("")
    lines += ["## Minimum-viscosity amplitude γ0,m per protocol, φ and μc", ""] + gm_table(data) + [""]
    lines += ["## Sources", ""] + [f"- **{k}**: {v}" for k, v in SOURCES] + [""]
    path = out / "validation.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path, checks
