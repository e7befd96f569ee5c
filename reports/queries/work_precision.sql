-- Figure work_precision (integrator study): eta* of each run against the study's reference run,
-- and the wall time it cost; one curve per integrator.
SELECT c.study, c.integrator, c.dt, c.is_reference, c.status, c.error,
       c.wall_seconds, c.strain_per_second, c.steps, c.eta_star, c.eta_star_err,
       ref.eta_star AS eta_star_reference, ref.eta_star_err AS eta_star_reference_err,
       ABS(c.eta_star - ref.eta_star) / NULLIF(ABS(ref.eta_star), 0) AS rel_deviation
FROM convergence c
  LEFT JOIN convergence ref ON ref.study = c.study AND ref.is_reference = 1
ORDER BY c.study, c.integrator, c.dt DESC;
