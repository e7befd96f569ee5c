-- Figure pair_distribution (paper: g(h, theta) maps for OS and RS at phi = 0.40, mu_c = 0),
-- for every run that recorded it.
SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed,
       g.h_lo, g.h_hi, g.theta_lo, g.theta_hi, g.g
FROM gofr g JOIN runs r USING (run_key)
WHERE r.status = 'done'
ORDER BY r.phi, r.mu, r.protocol, r.gamma0, r.theta0, r.seed, g.h_lo, g.theta_lo;
