-- Figure normal_stresses (paper: N1 and N2 under OS and under RS) and the N1, N2 tables.
-- Scaled by eta0 * gdot, as stored.
SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed, r.status,
       n.N1, n.N1_err, n.N2, n.N2_err
FROM runs r LEFT JOIN normal_stresses n USING (run_key)
ORDER BY r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed;
