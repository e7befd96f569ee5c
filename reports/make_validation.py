#!/usr/bin/python3
"""shearfarm validation report: validation.md and its figures from a validation database.

Run by `shearfarm validate` (which first runs the grid and tabulates the resistances):

    /usr/bin/python3 reports/make_validation.py --db validation.sqlite --grid quick --out DIR [--notes FILE]

--notes FILE prints the explanations the file gives (a section `## <check key>` each) under
those checks; --check-notes only reads the file, so that `shearfarm validate` refuses a bad one
before it runs the grid.

Exit status: 0 written (UNDECIDED and FAIL checks included), 2 for a database this report
cannot read or a notes file that is unreadable or names no check.
"""
import argparse
import os
import pathlib
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
if not os.access(os.environ.get("MPLCONFIGDIR", os.path.expanduser("~")), os.W_OK):
    os.environ["MPLCONFIGDIR"] = tempfile.mkdtemp(prefix="shearfarm-mpl-")

from shearfarm_report.database import DatabaseError, open_database  # noqa: E402


def main(argv):
    parser = argparse.ArgumentParser(prog="make_validation.py", description=__doc__.splitlines()[0])
    parser.add_argument("--db", help="results database of a validation (required but with --check-notes)")
    parser.add_argument("--grid", choices=("quick", "full"), default="quick")
    parser.add_argument("--out", default="validation", help="output directory")
    parser.add_argument("--notes", help="Markdown explanations of verdicts: a section '## <check>' each")
    parser.add_argument("--check-notes", action="store_true",
                        help="only read --notes and report what is wrong with it (before a long run)")
    args = parser.parse_args(argv)
    if not args.check_notes and not args.db:
        parser.error("the following arguments are required: --db")
    from shearfarm_report.validation.document import CHECK_KEYS
    from shearfarm_report.validation.notes import NotesError, read_notes
    try:
        notes = read_notes(args.notes, CHECK_KEYS) if args.notes else {}
    except NotesError as e:
        print(f"shearfarm validate: error: {e}", file=sys.stderr)
        return 2
    if args.check_notes:
        return 0
    try:
        con = open_database(args.db)
    except DatabaseError as e:
        print(f"shearfarm validate: error: {e}", file=sys.stderr)
        return 2
    from shearfarm_report.validation import build
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with con:
        path, checks = build(con, args.db, args.grid, out, notes)
    for c in checks:
        print(f"{c.verdict:9s} {c.key}" + ("  (explained)" if c.key in notes else ""))
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
