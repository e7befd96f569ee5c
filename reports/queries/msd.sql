-- Figure msd (paper: MSD against accumulated strain for OS and RS, and for RRS, at
-- phi = 0.55, mu_c = 0.5): the densest phi and the largest mu swept, every periodic protocol.
SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed,
       m.lag, m.strain, m.msd
FROM msd m JOIN runs r USING (run_key)
WHERE r.status = 'done' AND r.protocol IN ('os', 'rs', 'rrs')
  AND r.phi = (SELECT MAX(phi) FROM runs WHERE status = 'done' AND protocol IN ('os', 'rs', 'rrs'))
  AND r.mu = (SELECT MAX(mu) FROM runs WHERE status = 'done' AND protocol IN ('os', 'rs', 'rrs'))
ORDER BY r.protocol, r.gamma0, r.theta0, r.seed, m.lag;
