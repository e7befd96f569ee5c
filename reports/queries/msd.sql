-- Figure msd (paper: MSD against accumulated strain for OS and RS, and for RRS, at
-- phi = 0.55, mu_c = 0.5): that (phi, mu) when it has MSD rows, else the densest and then most
-- frictional one that has; every periodic protocol.
WITH chosen AS (
  SELECT r.phi, r.mu FROM runs r
  WHERE r.status = 'done' AND r.protocol IN ('os', 'rs', 'rrs')
    AND EXISTS (SELECT 1 FROM msd m WHERE m.run_key = r.run_key)
  ORDER BY (ABS(r.phi - 0.55) < 1e-9 AND ABS(r.mu - 0.5) < 1e-9) DESC, r.phi DESC, r.mu DESC
  LIMIT 1
)
SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed,
       m.lag, m.strain, m.msd
FROM msd m JOIN runs r USING (run_key) JOIN chosen c ON r.phi = c.phi AND r.mu = c.mu
WHERE r.status = 'done' AND r.protocol IN ('os', 'rs', 'rrs')
ORDER BY r.protocol, r.gamma0, r.theta0, r.seed, m.lag;
