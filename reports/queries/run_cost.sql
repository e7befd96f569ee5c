-- Table run_cost (not a figure): each run's wall time, strain, steps and the relative
-- standard error of eta*, failed and unfinished runs included.
SELECT run_key, protocol, phi, mu, gamma0, theta0, integrator, dt, status,
       wall_seconds, strain, steps, attempts, dt_halvings, eta_star, eta_star_err, rel_err
FROM run_cost
ORDER BY protocol, phi, mu, gamma0, theta0, run_key;
