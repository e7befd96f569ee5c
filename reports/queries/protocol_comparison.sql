-- Figure protocol_comparison (paper: OS vs RS vs RRS at phi = 0.55: viscosity budget, N1/N2,
-- D_eff, Z), at every phi where reversible rotary shear was run.
SELECT r.run_key, r.protocol, r.phi, r.mu, r.gamma0, r.theta0, r.seed, r.status,
       v.eta_star, v.eta_star_err, v.eta_star_hydro, v.eta_star_hydro_err,
       v.eta_star_contact, v.eta_star_contact_err,
       n.N1, n.N1_err, n.N2, n.N2_err,
       d.D_eff, d.D_eff_err, c.Z, c.Z_err
FROM runs r
  LEFT JOIN viscosity v USING (run_key)
  LEFT JOIN normal_stresses n USING (run_key)
  LEFT JOIN diffusivity d USING (run_key)
  LEFT JOIN coordination c USING (run_key)
WHERE r.protocol IN ('os', 'rs', 'rrs')
  AND r.phi IN (SELECT phi FROM runs WHERE protocol = 'rrs')
  AND r.mu IN (SELECT mu FROM runs WHERE protocol = 'rrs')
ORDER BY r.phi, r.mu, r.protocol, r.gamma0, r.theta0, r.seed;
