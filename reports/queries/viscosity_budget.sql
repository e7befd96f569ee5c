-- Figure viscosity_budget (paper: total, contact and hydrodynamic viscosity, OS and RS columns)
-- and the eta*_hydro, eta*_contact tables.
SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed, r.status,
       v.eta_star, v.eta_star_err,
       v.eta_star_hydro, v.eta_star_hydro_err, v.eta_star_contact, v.eta_star_contact_err
FROM runs r LEFT JOIN viscosity v USING (run_key)
ORDER BY r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed;
