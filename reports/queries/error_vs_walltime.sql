-- Figure error_vs_walltime (relative standard error of the running eta* against run wall time)
-- and the fitted exponent of rel_err ~ wall_seconds^b (b = -1/2 expected from batch means).
SELECT run_key, protocol, phi, mu, gamma0, cycle, strain, wall_seconds,
       eta_star_running, eta_star_running_err, rel_err
FROM error_vs_walltime
ORDER BY protocol, phi, mu, gamma0, run_key, cycle;
