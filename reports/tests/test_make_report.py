#!/usr/bin/python3
"""Checks of reports/make_report.py against a synthetic database, runnable without the C++ build:

    /usr/bin/python3 -m unittest discover -s reports/tests -v

The ctest suite (tests/test_report.cpp) runs the same checks through the `shearfarm` binary.
"""
import csv
import math
import pathlib
import re
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import unittest

HERE = pathlib.Path(__file__).resolve().parent
REPORTS = HERE.parent
SCRIPT = REPORTS / "make_report.py"
PYTHON = "/usr/bin/python3"   # Debian's, the one with python3-matplotlib

sys.path.insert(0, str(HERE))
import synthetic_sweep  # noqa: E402

VIEW_OF = {"eta_star": "viscosity", "eta_prime": "viscosity", "eta_dprime": "viscosity",
           "eta_star_hydro": "viscosity", "eta_star_contact": "viscosity",
           "N1": "normal_stresses", "N2": "normal_stresses", "Z": "coordination",
           "D_eff": "diffusivity", "msd_slope": "diffusivity"}
HAS_ERR = {k: k != "msd_slope" for k in VIEW_OF}


def make_sweep_database(path):
    """The database the report reads. Today synthetic; later a tiny real sweep."""
    synthetic_sweep.fill(path)


def add_gaps(path):
    """One failed run, one protocol not swept (RRS), one run still pending."""
    con = sqlite3.connect(path)
    failed = con.execute("SELECT run_key FROM runs WHERE protocol='os' AND phi=0.55 AND mu=0.5 "
                         "AND gamma0=0.5").fetchone()[0]
    pending = con.execute("SELECT run_key FROM runs WHERE protocol='rs' AND phi=0.40 AND mu=0.0 "
                          "AND gamma0=0.2").fetchone()[0]
    rrs = "SELECT run_key FROM runs WHERE protocol='rrs'"
    for table in ("results", "cycles", "msd", "gofr"):
        con.execute(f"DELETE FROM {table} WHERE run_key IN ({rrs}) OR run_key IN (?, ?)",
                    (failed, pending))
    con.execute("DELETE FROM runs WHERE protocol='rrs'")
    con.execute("UPDATE runs SET status='failed', attempts=3, error=? WHERE run_key=?",
                ("engine: particle overlap exceeded 10% of a1 | dt halved 4 times", failed))
    con.execute("UPDATE runs SET status='pending', steps=NULL, strain=NULL, wall_seconds=NULL "
                "WHERE run_key=?", (pending,))
    con.commit()
    con.close()
    return failed, pending


def run_report(db, out):
    return subprocess.run([PYTHON, str(SCRIPT), "--db", str(db), "--out", str(out)],
                          capture_output=True, text=True)


def altered_sweep_database(db, statement):
    """The synthetic sweep database at db, with one SQL statement applied."""
    make_sweep_database(db)
    con = sqlite3.connect(db)
    con.execute(statement)
    con.commit()
    con.close()
    return db


def number(text):
    return None if text == "" else float(text)


def close(a, b):
    if a is None or b is None:
        return a is None and b is None
    return math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-300)


def markdown_tables(text):
    """Blocks of consecutive lines starting with '|'."""
    blocks, current = [], []
    for line in text.splitlines():
        if line.startswith("|"):
            current.append(line)
        elif current:
            blocks.append(current)
            current = []
    if current:
        blocks.append(current)
    return blocks


def cells(line):
    return re.split(r"(?<!\\)\|", line.strip())[1:-1]


class ReportCase(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = pathlib.Path(tempfile.mkdtemp(prefix="shearfarm-report-test-"))
        cls.db = cls.tmp / "sweep.sqlite"
        make_sweep_database(cls.db)
        cls.out = cls.tmp / "report"
        cls.result = run_report(cls.db, cls.out)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_exit_and_index_path(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        self.assertIn(str(self.out / "index.md"), self.result.stdout)
        self.assertTrue((self.out / "index.html").is_file())

    def test_quantity_tables_equal_views(self):
        con = sqlite3.connect(self.db)
        checked = 0
        for quantity, view in VIEW_OF.items():
            for protocol in ("os", "rs", "rrs"):
                path = self.out / "tables" / f"{quantity}_{protocol}.csv"
                self.assertTrue(path.is_file(), path)
                rows = list(csv.reader(path.read_text().splitlines()))
                header = rows[0]
                for row in rows[1:]:
                    for k in range(1, len(header)):
                        if header[k].endswith(" err"):
                            continue
                        phi, mu = (float(v) for v in re.findall(r"=([0-9.]+)", header[k]))
                        ss = row[0].startswith("SS")
                        where = ("protocol='ss'" if ss else
                                 f"protocol='{protocol}' AND abs(gamma0-{float(row[0])})<1e-12")
                        cols = quantity + (f", {quantity}_err" if HAS_ERR[quantity] else "")
                        found = con.execute(f"SELECT {cols} FROM {view} WHERE {where} AND "
                                            f"abs(phi-?)<1e-12 AND abs(mu-?)<1e-12",
                                            (phi, mu)).fetchall()
                        if not found:
                            self.assertEqual(row[k], "")
                            continue
                        self.assertEqual(len(found), 1)
                        self.assertTrue(close(number(row[k]), found[0][0]), (path, row[0], k))
                        if HAS_ERR[quantity]:
                            self.assertTrue(close(number(row[k + 1]), found[0][1]))
                        checked += 1
                # Every view row of the protocol is in the table.
                n_view = con.execute(f"SELECT count(*) FROM {view} WHERE protocol=? AND "
                                     f"{quantity} IS NOT NULL", (protocol,)).fetchone()[0]
                n_csv = sum(1 for row in rows[1:] if not row[0].startswith("SS")
                            for k in range(1, len(header))
                            if not header[k].endswith(" err") and row[k] != "")
                self.assertEqual(n_view, n_csv, path)
        self.assertGreater(checked, 500)

    def test_cost_table_equals_view(self):
        con = sqlite3.connect(self.db)
        con.row_factory = sqlite3.Row
        view = {r["run_key"]: r for r in con.execute("SELECT * FROM run_cost")}
        rows = list(csv.DictReader((self.out / "tables" / "run_cost.csv").read_text().splitlines()))
        self.assertEqual(len(rows), len(view))
        for row in rows:
            v = view[row["run_key"]]
            for col in ("wall_seconds", "strain", "steps", "eta_star", "rel_err"):
                self.assertTrue(close(number(row[col]), v[col]), (row["run_key"], col))
            self.assertTrue(close(number(row["eta_star err"]), v["eta_star_err"]))

    def test_pine_and_minimum(self):
        rows = list(csv.DictReader(
            (self.out / "tables" / "pine_critical_amplitude.csv").read_text().splitlines()))
        for row in rows:
            phi = float(row["phi"])
            self.assertAlmostEqual(float(row["gamma_0c"]), 0.14 * phi ** -1.93)
            self.assertLess(float(row["gamma_0c_low"]), float(row["gamma_0c"]))
            self.assertGreater(float(row["gamma_0c_high"]), float(row["gamma_0c"]))
        rows = list(csv.DictReader(
            (self.out / "tables" / "minimum_viscosity_amplitude.csv").read_text().splitlines()))
        self.assertEqual(len(rows), 2 * 2 * 3 + 2)
        for row in rows:
            g, lo, hi = (float(row[k]) for k in ("gamma_0m", "gamma_0m_low", "gamma_0m_high"))
            self.assertTrue(0.05 < g < 5.0 and lo <= g <= hi, row)

    def test_figures_are_png(self):
        for name in ("viscosity", "viscosity_budget", "normal_stresses", "msd", "diffusivity",
                     "coordination", "pair_distribution", "protocol_comparison",
                     "error_vs_walltime", "work_precision"):
            data = (self.out / "figures" / f"{name}.png").read_bytes()
            self.assertEqual(data[:8], b"\x89PNG\r\n\x1a\n", name)
            self.assertEqual(data[12:16], b"IHDR", name)
            self.assertGreater(len(data), 5000, name)
            self.assertTrue((self.out / "figures" / f"{name}.svg").is_file())

    def test_markdown_tables_parse(self):
        files = list((self.out / "tables").glob("*.md")) + [self.out / "index.md"]
        n = 0
        for path in files:
            for block in markdown_tables(path.read_text()):
                width = len(cells(block[0]))
                self.assertGreater(width, 0)
                self.assertTrue(all(re.fullmatch(r"-{3,}:?", c.strip()) for c in cells(block[1])),
                                (path, block[1]))
                for line in block:
                    self.assertEqual(len(cells(line)), width, (path, line))
                n += 1
        self.assertGreater(n, 30)

    def test_figures_md_is_current(self):
        with tempfile.NamedTemporaryFile(suffix=".md") as f:
            subprocess.run([PYTHON, str(SCRIPT), "--figures-md", f.name], check=True)
            self.assertEqual(pathlib.Path(f.name).read_text(),
                             (REPORTS / "FIGURES.md").read_text(),
                             "reports/FIGURES.md is stale: regenerate with --figures-md")


class GapsCase(unittest.TestCase):
    def test_failed_run_and_missing_protocol(self):
        with tempfile.TemporaryDirectory() as tmp:
            db = pathlib.Path(tmp) / "gaps.sqlite"
            make_sweep_database(db)
            failed, pending = add_gaps(db)
            out = pathlib.Path(tmp) / "report"
            result = run_report(db, out)
            self.assertEqual(result.returncode, 0, result.stderr)
            index = (out / "index.md").read_text()
            self.assertIn("1 failed", index)
            self.assertIn("1 missing", index)
            self.assertIn(failed, index)
            self.assertIn("particle overlap exceeded", index)
            self.assertIn(pending, index)
            self.assertIn("RRS (reversible rotary shear) not swept", index)
            self.assertIn("protocol_comparison not made", index)
            for name in ("viscosity", "diffusivity", "msd", "coordination"):
                self.assertGreater((out / "figures" / f"{name}.png").stat().st_size, 5000)
            table = (out / "tables" / "eta_star_os.md").read_text()
            self.assertIn("| failed |", table)
            self.assertFalse((out / "tables" / "eta_star_rrs.csv").exists())


class ResumedSweepCase(unittest.TestCase):
    def test_grid_named_once_for_its_sweeps(self):
        """A grid resumed by several sweeps (or merged from shards) is one grid in the title."""
        with tempfile.TemporaryDirectory() as tmp:
            db = altered_sweep_database(
                pathlib.Path(tmp) / "resumed.sqlite",
                "INSERT INTO sweeps (sweep_id, grid_name, grid_text, started_at, finished_at, host, "
                "git_commit, build_flags, jobs) SELECT 2, grid_name, grid_text, "
                "'2024-06-02T08:00:00Z', '2024-06-02T09:00:00Z', host, git_commit, build_flags, jobs "
                "FROM sweeps WHERE sweep_id = 1")
            out = pathlib.Path(tmp) / "report"
            result = run_report(db, out)
            self.assertEqual(result.returncode, 0, result.stderr)
            first = (out / "index.md").read_text().splitlines()[0]
            self.assertEqual(first, "# shearfarm report: synthetic-tiny")


class VersionCase(unittest.TestCase):
    def test_other_schema_version_is_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            db = altered_sweep_database(pathlib.Path(tmp) / "v99.sqlite", "PRAGMA user_version = 99")
            result = run_report(db, pathlib.Path(tmp) / "report")
            self.assertNotEqual(result.returncode, 0)
            self.assertIn("schema version 99", result.stderr)
            self.assertIn(f"supports schema version {synthetic_sweep.SCHEMA_VERSION}", result.stderr)
            self.assertFalse((pathlib.Path(tmp) / "report" / "index.md").exists())


if __name__ == "__main__":
    unittest.main()
