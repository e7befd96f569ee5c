#include "engine/integrator.hpp"

namespace shearfarm {

std::unique_ptr<Integrator> make_explicit_verlet();
std::unique_ptr<Integrator> make_implicit(bool inertialess);

std::unique_ptr<Integrator> make_integrator(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::explicit_verlet: return make_explicit_verlet();
    case IntegratorKind::implicit: return make_implicit(false);
    case IntegratorKind::inertialess: return make_implicit(true);
  }
  return make_explicit_verlet();
}

}  // namespace shearfarm
