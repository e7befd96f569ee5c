#include "sweep/fresh_simulation.hpp"

#include <fstream>

#include "engine/configuration.hpp"

namespace shearfarm {

Simulation fresh_simulation(const Scene& scene) {
  if (!scene.init_file) return Simulation(scene);
  std::ifstream in(*scene.init_file);
  if (!in) throw InputError("init_file = '" + *scene.init_file + "': cannot open");
  return Simulation(scene, read_configuration(in, scene.radius_ratio));
}

}  // namespace shearfarm
