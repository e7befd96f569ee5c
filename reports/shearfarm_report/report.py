"""Builds the whole report of one database: tables, figures and the index that lists them."""
import datetime
import pathlib
import sqlite3
import sys
import traceback

from . import (convergence, cost, document, figures, minimum_viscosity, pine, protocols,
               quantities, quantity_tables, sweep_state, tables)
from .database import SUPPORTED_SCHEMA_VERSION, query_text, run_query
from .document import Bullets, FigureBlock, Heading, Paragraph, TableBlock
from .figures.common import Drawing
from .points import collect

SECTIONS = (  # (heading, quantities tabled in it)
    ("Viscosity η*, η', η''", (quantities.ETA_STAR, quantities.ETA_PRIME, quantities.ETA_DPRIME)),
    ("Viscosity budget (hydrodynamic / contact)",
     (quantities.ETA_STAR_HYDRO, quantities.ETA_STAR_CONTACT)),
    ("Normal stress differences", (quantities.N1, quantities.N2)),
    ("Coordination number", (quantities.Z,)),
    ("Diffusivity", (quantities.D_EFF, quantities.MSD_SLOPE)),
)


# The integrator study at the default scenes (`shearfarm converge`, see docs/time-step.md),
# as measured for this version: shown when the database holds no study of its own. The file
# holds the rows only; their table comes from the project's schema.
BUNDLED_STUDY = pathlib.Path(__file__).resolve().parent.parent / "data" / "work_precision.sql"
SCHEMA_DIR = pathlib.Path(__file__).resolve().parent.parent.parent / "schema"


def bundled_study_rows():
    con = sqlite3.connect(":memory:")
    con.row_factory = sqlite3.Row
    try:
        for migration in sorted(SCHEMA_DIR.glob("*.sql")):
            con.executescript(migration.read_text())
        con.executescript(BUNDLED_STUDY.read_text())
        return run_query(con, "work_precision")
    finally:
        con.close()


class Report:
    def __init__(self, con, db_path, out):
        self.con, self.db_path, self.out = con, pathlib.Path(db_path), pathlib.Path(out)
        self.tables_dir, self.figures_dir = self.out / "tables", self.out / "figures"
        self._rows = {}
        self.bundled_study = False   # the work-precision rows come from BUNDLED_STUDY
        self.blocks = []
        self.gaps = []          # one line per gap, for the index's "Gaps" section
        self.figures_made, self.figures_skipped = [], []

    def rows(self, query):
        if query not in self._rows:
            rows = run_query(self.con, query)
            if not rows and query == "work_precision" and BUNDLED_STUDY.exists():
                rows = bundled_study_rows()
                self.bundled_study = bool(rows)
            self._rows[query] = rows
        return self._rows[query]

    def table_block(self, table):
        paths = tables.write(table, self.tables_dir)
        return TableBlock(table, {ext: p.relative_to(self.out).as_posix()
                                  for ext, p in paths.items()})

    # --- sections -----------------------------------------------------------------------------

    def sweep_section(self, state):
        c = state.counts
        blocks = [Heading("Sweep", anchor="sweep"),
                  Paragraph(f"Database `{self.db_path}`, schema version {SUPPORTED_SCHEMA_VERSION}. "
                            f"Runs: {c['done']} done, {c['failed']} failed, {c['missing']} missing "
                            f"(pending or running), {c['total']} in the grid."),
                  self.table_block(sweep_state.provenance_table(state)),
                  self.table_block(sweep_state.status_table(state))]
        if state.failed:
            blocks.append(self.table_block(sweep_state.failed_table(state)))
        if state.missing:
            blocks.append(self.table_block(sweep_state.missing_table(state)))
        for r in state.failed:
            self.gaps.append(f"Failed run {r['run_key']} ({protocols.NAMES[r['protocol']]}, "
                             f"{sweep_state._point(r)}): {r['error'] or 'no error text recorded'}")
        if state.missing:
            self.gaps.append(f"{len(state.missing)} run(s) missing (pending or running): "
                             "listed under Sweep; their grid points are gaps.")
        for p in state.absent_protocols:
            named = " (the grid names it)" if p in state.grid_protocols else ""
            self.gaps.append(f"{protocols.NAMES[p]} ({protocols.LONG_NAMES[p]}) not swept{named}: "
                             "no runs, so no tables or curves for it.")
        return blocks

    def quantity_sections(self):
        blocks = []
        unknown = []
        for heading, qs in SECTIONS:
            blocks.append(Heading(heading, 3))
            for q in qs:
                if q.err:
                    values = [p for p in collect(self.rows(q.query), q.key, q.err) if p.has_value]
                    n = sum(1 for p in values if p.err is None)
                    if n:
                        unknown.append(f"{q.name}: {n} of {len(values)}")
                made = quantity_tables.build(self.rows(q.query), q)
                if not made:
                    blocks.append(Paragraph(f"{q.name}: no runs in the database."))
                blocks += [self.table_block(t) for t in made]
            if qs[0] is quantities.D_EFF:
                phis = {r["phi"] for r in self.rows("diffusivity")}
                blocks.append(self.table_block(pine.table(phis)))
        if unknown:
            self.gaps.append("Values with no standard error (error unknown; no error bar): "
                             + "; ".join(unknown) + ".")
        return blocks

    def derived_section(self):
        eta = collect(self.rows("viscosity"), quantities.ETA_STAR.key, quantities.ETA_STAR.err)
        t = minimum_viscosity.table(eta)
        for row in t.rows:
            if row[3] is None:
                self.gaps.append(f"γ0,m not determined for {row[0]} φ={row[1]} μc={row[2]}: "
                                 f"{row[-1]}")
        return [Heading("Derived: minimum-viscosity amplitude γ0,m", 3), self.table_block(t)]

    def cost_section(self):
        fit = cost.exponent_table(self.rows("error_vs_walltime"))
        blocks = [Heading("Cost: error against run time", 3),
                  Paragraph("Error against wall time: " + cost.exponent_summary(fit) + "."),
                  self.table_block(fit),
                  self.table_block(cost.cost_table(self.rows("run_cost")))]
        study = self.rows("work_precision")
        if study:
            blocks += [Heading("Work-precision (integrator study)", 3)]
            if self.bundled_study:
                blocks.append(Paragraph(
                    "This database holds no integrator study: shown is the one bundled with this "
                    f"version (`reports/{BUNDLED_STUDY.parent.name}/{BUNDLED_STUDY.name}`, the default scenes). "
                    "`shearfarm converge --db` on this database replaces it with your own."))
            blocks.append(self.table_block(convergence.table(study)))
        return blocks

    def figure_section(self):
        blocks = [Heading("Figures", anchor="figures")]
        for n, module in enumerate(figures.ALL, 1):
            title = f"Figure {n}. {module.TITLE}"
            try:
                drawing = module.draw(self.rows(module.QUERY))
            except Exception as e:   # one figure's bug must not cost the whole report
                traceback.print_exc(file=sys.stderr)
                drawing = Drawing(reason=f"drawing failed ({type(e).__name__}: {e})")
            if drawing.figure is None:
                self.figures_skipped.append((module, drawing.reason))
                blocks += [Heading(title, 4),
                           Paragraph(f"Not made: {drawing.reason}. (Paper: {module.PAPER}.)")]
                continue
            png = figures.style.save(drawing.figure, self.figures_dir, module.NAME)
            self.figures_made.append((module, png))
            rel = png.relative_to(self.out).as_posix()
            notes = [f"Paper: {module.PAPER}. Query: reports/queries/{module.QUERY}.sql."]
            notes += drawing.notes
            blocks.append(FigureBlock(title, rel, [rel[:-4] + ".svg"], notes))
        return blocks

    # --- the whole ------------------------------------------------------------------------------

    def build(self):
        self.out.mkdir(parents=True, exist_ok=True)
        state = sweep_state.load(self.rows("sweep_provenance"), self.rows("run_status"))
        # Each grid once, in the order of its first sweep (a resumed or merged grid has several).
        grid = ", ".join(dict.fromkeys(s["grid_name"] for s in state.sweeps)) or "unknown grid"
        sweep = self.sweep_section(state)
        figs = self.figure_section()
        body = ([Heading("Tables", 2, "tables")] + self.quantity_sections()
                + self.derived_section() + self.cost_section())
        for module, reason in self.figures_skipped:
            self.gaps.append(f"Figure {module.NAME} not made: {reason}.")
        now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        contents = ([b.title for b in figs if isinstance(b, FigureBlock)]
                    + [f"Table {b.table.name}: {b.table.title}" for b in body
                       if isinstance(b, TableBlock)])
        self.blocks = ([Heading(f"shearfarm report: {grid}", 1),
                        Paragraph(f"Generated {now} by reports/make_report.py from `{self.db_path}`. "
                                  "Every number comes from the database through the SQL in "
                                  "reports/queries/; nothing is interpolated into a gap."),
                        Heading("Contents", 2), Bullets(contents)]
                       + sweep
                       + [Heading("Gaps", 2, "gaps"),
                          Paragraph("What is missing from this report and why." if self.gaps else
                                    "None: every run is done and every figure could be made.")]
                       + ([Bullets(self.gaps)] if self.gaps else [])
                       + figs + body)
        (self.out / "index.md").write_text(document.markdown(self.blocks), encoding="utf-8")
        (self.out / "index.html").write_text(
            document.html_page(f"shearfarm report: {grid}", self.blocks), encoding="utf-8")
        return self.out / "index.md"


def figures_markdown():
    """reports/FIGURES.md: each figure with the SQL it is drawn from (for the README)."""
    out = ["# Figures from SQL", "",
           "Each figure of `shearfarm report` is drawn from one query in `reports/queries/`, "
           "which reads the views and tables of `schema/001_init.sql`. Queries list every run "
           "of the grid (done or not), so a failed or unfinished run is drawn as a gap; "
           "`make_report.py --figures-md` regenerates this file.", ""]
    for n, module in enumerate(figures.ALL, 1):
        out += [f"## {n}. `{module.NAME}`: {module.TITLE}", "",
                f"Paper: {module.PAPER}. Files: `figures/{module.NAME}.png`, "
                f"`figures/{module.NAME}.svg`.", "", "```sql",
                query_text(module.QUERY).rstrip("\n"), "```", ""]
    out += ["## Queries for tables and the index only", ""]
    for name in ("run_cost", "sweep_provenance", "run_status"):
        out += [f"### `{name}`", "", "```sql", query_text(name).rstrip("\n"), "```", ""]
    return "\n".join(out)
