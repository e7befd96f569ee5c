"""The validation report (`shearfarm validate`): the paper's claims and independent published
results, each checked with a number against the runs of a validation database (every seed of a point averaged, as in points.py).

Every check states its claim and source, the measured value with its error, the tolerance and
why, and a verdict: PASS, FAIL or UNDECIDED. A check without the data to decide says what would
decide it; it never passes for lack of data. The report reads only the database.

Modules: sources (published numbers and laws), common (the data and verdicts), rheology_checks
and dynamics_checks (the paper's claims), literature_checks, figures, document (build).
"""
from .document import build

__all__ = ["build"]
