-- shearfarm results database, schema version 2: what the farm needs to resume and report.
-- Applied by sweep/database.cpp when PRAGMA user_version < 2. Adds columns only: every name of
-- version 1 keeps its meaning.

-- One row per `shearfarm sweep` invocation (sweeps.finished_at stays NULL while it runs or
-- when it was killed).
ALTER TABLE sweeps ADD COLUMN status TEXT;          -- running | done | interrupted | incomplete
ALTER TABLE sweeps ADD COLUMN pid INTEGER;          -- process id of the sweep
ALTER TABLE sweeps ADD COLUMN heartbeat_at TEXT;    -- last sign of life (ISO 8601 UTC)
ALTER TABLE sweeps ADD COLUMN runs_total INTEGER;   -- runs in the grid
ALTER TABLE sweeps ADD COLUMN runs_executed INTEGER;  -- runs this invocation computed (resumed included)
ALTER TABLE sweeps ADD COLUMN runs_failed INTEGER;  -- runs of the grid failed at the end

-- runs.sweep_id is the latest sweep whose grid holds the run; sweep_runs lists every grid a run
-- belongs to, so that a report can select one grid's runs.
CREATE TABLE sweep_runs (
  sweep_id INTEGER NOT NULL REFERENCES sweeps(sweep_id),
  run_key  TEXT NOT NULL REFERENCES runs(run_key),
  PRIMARY KEY (sweep_id, run_key)
);

ALTER TABLE runs ADD COLUMN preshear_key TEXT;      -- the pre-shear state the run starts from
ALTER TABLE runs ADD COLUMN cost_estimate REAL;     -- cost model: predicted wall seconds on one core
ALTER TABLE runs ADD COLUMN updated_at TEXT;        -- last progress write (checkpoint, status change)

CREATE INDEX runs_by_status ON runs(status);
