#include "engine/integrator.hpp"

namespace shearfarm {
std::unique_ptr<Integrator> make_implicit(bool inertialess) {
  throw InputError(std::string("integrator ") + (inertialess ? "inertialess" : "implicit") + " is not available yet: allowed explicit");
}
}  // namespace shearfarm
