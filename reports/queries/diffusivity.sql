-- Figure diffusivity (paper: D_eff against gamma0 with the Pine et al. band) and the
-- D_eff and MSD-slope tables.
SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed, r.status,
       d.D_eff, d.D_eff_err, d.msd_slope
FROM runs r LEFT JOIN diffusivity d USING (run_key)
ORDER BY r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed;
