#pragma once
// What a run measures, as data: per-cycle records and cycle-averaged results with errors.
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace shearfarm {

inline constexpr double unknown = std::numeric_limits<double>::quiet_NaN();

// A stress-derived quantity with its hydrodynamic and contact parts.
struct Split {
  double total = 0, hydro = 0, contact = 0;
};

// One shear cycle (one strain unit in ss).
struct CycleRecord {
  int cycle = 0;                 // 0-based measured cycle
  double strain = 0;             // accumulated measured strain at the cycle end
  double wall_seconds = 0;       // wall time of the run up to the cycle end
  Split eta_prime, eta_dprime, eta_star, N1, N2;
  double Z = 0;
  double eta_star_running = unknown, eta_star_running_err = unknown;
};

// A mean with its standard error; err is NaN when unknown (too few cycles).
struct Estimate {
  double value = unknown;
  double err = unknown;
};

struct SplitEstimate {
  Estimate total, hydro, contact;
};

struct MsdPoint {
  int lag = 0;            // in cycles (strain units for ss)
  double strain = 0;      // gamma_t of the lag
  double msd = 0, x = 0, y = 0, z = 0;   // <(dr/d)^2>, d = 2 a1
};

struct RunResult {
  SplitEstimate eta_prime, eta_dprime, eta_star, N1, N2;
  Estimate Z;
  Estimate D_eff, D_x, D_y, D_z;
  double msd_slope = unknown;
  int transient_cycles = 0;
  int cycles = 0;
  long long steps = 0;
  double strain = 0;             // measured strain
  double wall_seconds = 0;
  double dt = 0;
  double solver_iterations = 0;  // mean linear-solver iterations per step (implicit integrators)
  std::vector<MsdPoint> msd;
};

}  // namespace shearfarm
