-- Index (not a figure): every run's state, with the error text of failed runs.
SELECT run_key, sweep_id, protocol, phi, mu, gamma0, theta0, seed, status, attempts, error,
       started_at, finished_at
FROM runs
ORDER BY protocol, phi, mu, gamma0, theta0, seed;
