#pragma once
// A simulation from the scene's own start: a seeded random state, or the configuration file
// the scene names (read as `shearfarm run --init` reads it).
#include "engine/simulation.hpp"

namespace shearfarm {

Simulation fresh_simulation(const Scene& scene);

// Strain simulated by `steps` steps of `sim` at its current time step (gdot * dt per step).
inline double strain_of_steps(const Simulation& sim, long long steps) {
  return static_cast<double>(steps) * sim.time_step() * sim.scene().shear_rate;
}

}  // namespace shearfarm
