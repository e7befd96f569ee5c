#!/usr/bin/env python3
"""Writes the convergence table of a results database (`shearfarm converge --db`) as the SQL text
the report falls back on when a database holds no integrator study of its own:
    python3 reports/bundle_study.py STUDY.sqlite reports/data/work_precision.sql "how it was run"
"""
import math
import sqlite3
import sys


def literal(v):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "NULL"
    if isinstance(v, (int, float)):
        return repr(v)
    return "'" + str(v).replace("'", "''") + "'"


def main(db, out, provenance):
    con = sqlite3.connect(db)
    if not con.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'convergence'").fetchone():
        sys.exit(f"{db}: no convergence table")
    # Rows only: the report creates the table from schema/*.sql.
    lines = [f"-- {line}" for line in provenance.splitlines()]
    cols = [r[1] for r in con.execute("PRAGMA table_info(convergence)")]
    for row in con.execute(f"SELECT {', '.join(cols)} FROM convergence ORDER BY study, integrator, dt"):
        values = ", ".join(literal(v) for v in row)
        lines.append(f"INSERT INTO convergence ({', '.join(cols)}) VALUES ({values});")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
