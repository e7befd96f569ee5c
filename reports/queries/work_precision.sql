-- Figure work_precision (integrator study): eta*, N2, Z and D_eff of each run against the
-- study's reference run (the finest explicit one), with standard errors, and the wall time and
-- strain per wall-second each cost; one curve per integrator.
SELECT c.study, c.integrator, c.dt, c.is_reference, c.status, c.error,
       c.wall_seconds, c.strain_per_second, c.steps,
       c.eta_star, c.eta_star_err, ref.eta_star AS eta_star_reference, ref.eta_star_err AS eta_star_reference_err,
       c.N2, c.N2_err, ref.N2 AS N2_reference, ref.N2_err AS N2_reference_err,
       c.Z, c.Z_err, ref.Z AS Z_reference, ref.Z_err AS Z_reference_err,
       c.D_eff, c.D_eff_err, ref.D_eff AS D_eff_reference, ref.D_eff_err AS D_eff_reference_err,
       ref.strain_per_second AS reference_strain_per_second,
       ABS(c.eta_star - ref.eta_star) / NULLIF(ABS(ref.eta_star), 0) AS rel_deviation
FROM convergence c
  LEFT JOIN convergence ref ON ref.study = c.study AND ref.is_reference = 1
ORDER BY c.study, c.integrator, c.dt DESC;
