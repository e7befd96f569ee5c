-- shearfarm results database, schema version 1.
-- Applied by sweep/database.cpp when PRAGMA user_version < 1; the version is set by the migrator.
-- Every stored average has a standard error column (<name>_err, NULL when unknown);
-- viscosities are relative to eta0, normal stress differences are scaled by eta0 * gdot.

CREATE TABLE sweeps (
  sweep_id     INTEGER PRIMARY KEY,
  grid_name    TEXT NOT NULL,
  grid_text    TEXT NOT NULL,
  started_at   TEXT NOT NULL,           -- ISO 8601 UTC
  finished_at  TEXT,
  host         TEXT,
  git_commit   TEXT,
  build_flags  TEXT,
  jobs         INTEGER
);

CREATE TABLE runs (
  run_key          TEXT PRIMARY KEY,    -- hash of canonical parameters + model version
  sweep_id         INTEGER REFERENCES sweeps(sweep_id),
  protocol         TEXT NOT NULL CHECK (protocol IN ('ss','os','rs','rrs')),
  phi              REAL NOT NULL,
  mu               REAL NOT NULL,
  gamma0           REAL,                -- NULL for ss
  theta0           REAL,                -- rrs only
  seed             INTEGER NOT NULL,
  particles        INTEGER NOT NULL,
  radius_ratio     REAL NOT NULL,
  stokes           REAL NOT NULL,
  kn               REAL NOT NULL,
  kt               REAL NOT NULL,
  h_in             REAL NOT NULL,
  h_out            REAL NOT NULL,
  preshear_strain  REAL NOT NULL,
  min_strain       REAL NOT NULL,
  max_strain       REAL NOT NULL,
  target_error     REAL,
  integrator       TEXT NOT NULL,
  dt               REAL NOT NULL,       -- time step actually used (after any halving), in units of a1 = eta0 = rho = 1
  dt_halvings      INTEGER NOT NULL DEFAULT 0,
  model_version    TEXT NOT NULL,
  params_json      TEXT NOT NULL,       -- canonical parameters as hashed
  status           TEXT NOT NULL CHECK (status IN ('pending','running','done','failed')),
  attempts         INTEGER NOT NULL DEFAULT 0,
  error            TEXT,
  steps            INTEGER,
  strain           REAL,                -- measured strain accumulated
  wall_seconds     REAL,
  started_at       TEXT,
  finished_at      TEXT
);

CREATE TABLE results (
  run_key TEXT PRIMARY KEY REFERENCES runs(run_key),
  eta_prime REAL, eta_prime_err REAL, eta_prime_hydro REAL, eta_prime_hydro_err REAL, eta_prime_contact REAL, eta_prime_contact_err REAL,
  eta_dprime REAL, eta_dprime_err REAL, eta_dprime_hydro REAL, eta_dprime_hydro_err REAL, eta_dprime_contact REAL, eta_dprime_contact_err REAL,
  eta_star REAL, eta_star_err REAL, eta_star_hydro REAL, eta_star_hydro_err REAL, eta_star_contact REAL, eta_star_contact_err REAL,
  N1 REAL, N1_err REAL, N1_hydro REAL, N1_hydro_err REAL, N1_contact REAL, N1_contact_err REAL,
  N2 REAL, N2_err REAL, N2_hydro REAL, N2_hydro_err REAL, N2_contact REAL, N2_contact_err REAL,
  Z REAL, Z_err REAL,
  D_eff REAL, D_eff_err REAL,
  D_x REAL, D_x_err REAL, D_y REAL, D_y_err REAL, D_z REAL, D_z_err REAL,
  msd_slope REAL,
  transient_cycles INTEGER,
  cycles INTEGER
);

CREATE TABLE cycles (
  run_key TEXT NOT NULL REFERENCES runs(run_key),
  cycle INTEGER NOT NULL,               -- 0-based measured cycle (strain unit for ss)
  strain REAL NOT NULL,                 -- accumulated measured strain at the cycle end
  wall_seconds REAL NOT NULL,           -- run wall time spent up to the cycle end
  eta_prime REAL, eta_prime_hydro REAL, eta_prime_contact REAL,
  eta_dprime REAL, eta_dprime_hydro REAL, eta_dprime_contact REAL,
  eta_star REAL, eta_star_hydro REAL, eta_star_contact REAL,
  N1 REAL, N1_hydro REAL, N1_contact REAL,
  N2 REAL, N2_hydro REAL, N2_contact REAL,
  Z REAL,
  eta_star_running REAL,                -- running estimate of eta* over the steady cycles so far
  eta_star_running_err REAL,            -- its batch-means standard error (NULL when unknown)
  PRIMARY KEY (run_key, cycle)
);

CREATE TABLE msd (
  run_key TEXT NOT NULL REFERENCES runs(run_key),
  lag INTEGER NOT NULL,                 -- lag in cycles (strain units for ss)
  strain REAL NOT NULL,                 -- accumulated strain gamma_t of the lag
  msd REAL NOT NULL, msd_x REAL NOT NULL, msd_y REAL NOT NULL, msd_z REAL NOT NULL,  -- <(dr/d)^2>, d = 2 a1
  PRIMARY KEY (run_key, lag)
);

CREATE TABLE gofr (
  run_key TEXT NOT NULL REFERENCES runs(run_key),
  h_lo REAL NOT NULL, h_hi REAL NOT NULL,
  theta_lo REAL NOT NULL, theta_hi REAL NOT NULL,
  g REAL NOT NULL,
  PRIMARY KEY (run_key, h_lo, theta_lo)
);

-- Work-precision study (shearfarm converge): one row per (scene, integrator, dt).
CREATE TABLE convergence (
  study TEXT NOT NULL,                  -- scene label, e.g. 'os phi=0.55 mu=0.5 gamma0=1'
  integrator TEXT NOT NULL,
  dt REAL NOT NULL,
  is_reference INTEGER NOT NULL DEFAULT 0,
  wall_seconds REAL NOT NULL,
  strain_per_second REAL NOT NULL,
  steps INTEGER NOT NULL,
  eta_star REAL, eta_star_err REAL, N2 REAL, N2_err REAL, Z REAL, Z_err REAL, D_eff REAL, D_eff_err REAL,
  status TEXT NOT NULL DEFAULT 'done',
  error TEXT,
  PRIMARY KEY (study, integrator, dt)
);

-- Views the figures read. Errors travel with every value.
CREATE VIEW viscosity AS
  SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed, r.integrator,
         x.eta_star, x.eta_star_err, x.eta_prime, x.eta_prime_err, x.eta_dprime, x.eta_dprime_err,
         x.eta_star_hydro, x.eta_star_hydro_err, x.eta_star_contact, x.eta_star_contact_err,
         x.cycles, x.transient_cycles, r.strain, r.wall_seconds
  FROM runs r JOIN results x USING (run_key) WHERE r.status = 'done';

CREATE VIEW normal_stresses AS
  SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed,
         x.N1, x.N1_err, x.N1_hydro, x.N1_hydro_err, x.N1_contact, x.N1_contact_err,
         x.N2, x.N2_err, x.N2_hydro, x.N2_hydro_err, x.N2_contact, x.N2_contact_err
  FROM runs r JOIN results x USING (run_key) WHERE r.status = 'done';

CREATE VIEW coordination AS
  SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed, x.Z, x.Z_err
  FROM runs r JOIN results x USING (run_key) WHERE r.status = 'done';

CREATE VIEW diffusivity AS
  SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed,
         x.D_eff, x.D_eff_err, x.D_x, x.D_x_err, x.D_y, x.D_y_err, x.D_z, x.D_z_err, x.msd_slope
  FROM runs r JOIN results x USING (run_key) WHERE r.status = 'done';

CREATE VIEW error_vs_walltime AS
  SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, c.cycle, c.strain, c.wall_seconds,
         c.eta_star_running, c.eta_star_running_err,
         c.eta_star_running_err / NULLIF(ABS(c.eta_star_running), 0) AS rel_err
  FROM runs r JOIN cycles c USING (run_key);

CREATE VIEW run_cost AS
  SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.integrator, r.dt, r.status,
         r.wall_seconds, r.strain, r.steps, r.attempts, r.dt_halvings,
         x.eta_star, x.eta_star_err, x.eta_star_err / NULLIF(ABS(x.eta_star), 0) AS rel_err
  FROM runs r LEFT JOIN results x USING (run_key);
