"""The report's figures, one module per paper figure, each drawn from one SQL query
(reports/queries/<NAME>.sql): NAME, QUERY, TITLE, PAPER and draw(rows) -> Drawing."""
from . import (coordination, diffusivity, error_vs_walltime, msd, normal_stresses,
               pair_distribution, protocol_comparison, viscosity, viscosity_budget,
               work_precision)

# In the paper's order, then the cost figures.
ALL = (viscosity, viscosity_budget, normal_stresses, msd, diffusivity, coordination,
       pair_distribution, protocol_comparison, error_vs_walltime, work_precision)
