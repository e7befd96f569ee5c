-- Figure viscosity (paper: complex viscosity for OS, RS, SS) and the eta*, eta', eta'' tables.
-- Every run of the grid is listed, so a failed or unfinished run shows as a gap, not as a missing row.
SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed, r.status,
       v.eta_star, v.eta_star_err, v.eta_prime, v.eta_prime_err, v.eta_dprime, v.eta_dprime_err
FROM runs r LEFT JOIN viscosity v USING (run_key)
ORDER BY r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed;
