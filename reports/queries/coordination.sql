-- Figure coordination (paper: coordination number Z, OS left, RS right) and the Z table.
SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed, r.status,
       c.Z, c.Z_err
FROM runs r LEFT JOIN coordination c USING (run_key)
ORDER BY r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed;
