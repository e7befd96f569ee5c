"""What the database says about the sweep itself: provenance, and which runs are done, failed
or missing (still pending or running), and which protocols were never swept."""
import tomllib
from dataclasses import dataclass, field

from . import formatting, protocols
from .tables import Column, Table


@dataclass
class SweepState:
    sweeps: list
    runs: list
    counts: dict = field(default_factory=dict)        # done / failed / missing / total
    by_protocol: dict = field(default_factory=dict)   # protocol -> counts
    absent_protocols: list = field(default_factory=list)   # paper protocols without any run
    grid_protocols: list = field(default_factory=list)     # protocols the grid text names

    @property
    def failed(self):
        return [r for r in self.runs if r["status"] == "failed"]

    @property
    def missing(self):
        return [r for r in self.runs if r["status"] in ("pending", "running")]


def _grid_protocols(grid_text):
    """Protocols named in a TOML grid (any key 'protocol' or 'protocols'); [] if unreadable."""
    try:
        grid = tomllib.loads(grid_text or "")
    except tomllib.TOMLDecodeError:
        return []
    found = []

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k in ("protocol", "protocols"):
                    values = v if isinstance(v, list) else [v]
                    found.extend(str(x).lower() for x in values if isinstance(x, str))
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)
    walk(grid)
    return [p for p in protocols.ORDER if p in found]


def _count(runs):
    c = {"done": 0, "failed": 0, "missing": 0}
    for r in runs:
        c["missing" if r["status"] in ("pending", "running") else r["status"]] += 1
    c["total"] = len(runs)
    return c


def load(sweep_rows, run_rows):
    state = SweepState(sweep_rows, run_rows)
    state.counts = _count(run_rows)
    present = sorted({r["protocol"] for r in run_rows}, key=protocols.ORDER.index)
    state.by_protocol = {p: _count([r for r in run_rows if r["protocol"] == p]) for p in present}
    for s in sweep_rows:
        state.grid_protocols += [p for p in _grid_protocols(s["grid_text"])
                                 if p not in state.grid_protocols]
    state.absent_protocols = [p for p in protocols.ORDER if p not in present]
    return state


def _point(r):
    parts = [f"φ={formatting.phi(r['phi'])}", f"μc={formatting.parameter(r['mu'])}"]
    if r["gamma0"] is not None:
        parts.append(f"γ0={formatting.parameter(r['gamma0'])}")
    if r["theta0"] is not None:
        parts.append(f"θ0={r['theta0']:.4g}")
    return ", ".join(parts)


def provenance_table(state):
    t = Table("sweep_provenance", "Sweep provenance",
              [Column("sweep_id", "sweep", "sweep", "number"),
               Column("grid_name", "grid", "grid", "text"),
               Column("git_commit", "commit", "commit", "text"),
               Column("host", "host", "host", "text"),
               Column("started_at", "started (UTC)", "started", "text"),
               Column("finished_at", "finished (UTC)", "finished", "text"),
               Column("jobs", "jobs", "jobs", "number"),
               Column("build_flags", "build", "build", "text")])
    for s in state.sweeps:
        t.rows.append([s["sweep_id"], s["grid_name"], s["git_commit"], s["host"], s["started_at"],
                       s["finished_at"] or "not finished", s["jobs"], s["build_flags"]])
    if not state.sweeps:
        t.notes.append("The sweeps table is empty: provenance unknown.")
    return t


def status_table(state):
    t = Table("run_status", "Runs: done, failed, missing (pending or running)",
              [Column("protocol", "protocol", "protocol", "text"),
               Column("done", "done", "done", "number"),
               Column("failed", "failed", "failed", "number"),
               Column("missing", "missing", "missing", "number"),
               Column("total", "total", "total", "number")])
    for p, c in state.by_protocol.items():
        t.rows.append([protocols.NAMES[p], c["done"], c["failed"], c["missing"], c["total"]])
    c = state.counts
    t.rows.append(["all", c["done"], c["failed"], c["missing"], c["total"]])
    for p in state.absent_protocols:
        named = " although the grid names it" if p in state.grid_protocols else ""
        t.notes.append(f"{protocols.NAMES[p]} ({protocols.LONG_NAMES[p]}): not swept{named} — "
                       "no runs in the database; its tables and curves are absent.")
    return t


def failed_table(state):
    t = Table("failed_runs", "Failed runs and their errors",
              [Column("run_key", "run", "run", "text"),
               Column("protocol", "protocol", "protocol", "text"),
               Column("point", "grid point", "grid point", "text"),
               Column("attempts", "attempts", "attempts", "number"),
               Column("error", "error", "error", "text")])
    for r in state.failed:
        t.rows.append([r["run_key"], protocols.NAMES[r["protocol"]], _point(r), r["attempts"],
                       r["error"] or "(no error text recorded)"])
    return t


def missing_table(state):
    t = Table("missing_runs", "Missing runs (in the grid, not finished: pending or running)",
              [Column("run_key", "run", "run", "text"),
               Column("protocol", "protocol", "protocol", "text"),
               Column("point", "grid point", "grid point", "text"),
               Column("status", "status", "status", "text"),
               Column("attempts", "attempts", "attempts", "number")])
    for r in state.missing:
        t.rows.append([r["run_key"], protocols.NAMES[r["protocol"]], _point(r), r["status"],
                       r["attempts"]])
    return t
