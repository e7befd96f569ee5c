#pragma once
// A scene: every parameter of one simulation (declared in engine/scene_parameters.hpp, with the
// paper's defaults from engine/constants.hpp), and what follows from them.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "engine/constants.hpp"
#include "engine/contact_law.hpp"
#include "engine/input_error.hpp"
#include "engine/scene_parameters.hpp"

namespace shearfarm {

enum class Protocol { steady, oscillatory, rotary, reversible_rotary };
enum class IntegratorKind { explicit_verlet, implicit, inertialess };

std::string to_string(Protocol p);            // "ss", "os", "rs", "rrs"
Protocol protocol_from_string(const std::string& s);   // throws InputError
std::string to_string(IntegratorKind k);      // "explicit", "implicit", "inertialess"
IntegratorKind integrator_from_string(const std::string& s);

struct Scene {
#define SHEARFARM_SCENE_MEMBER(type, name, default_value, ...) type name = default_value;
  SHEARFARM_SCENE_PARAMETERS(SHEARFARM_SCENE_MEMBER)
#undef SHEARFARM_SCENE_MEMBER

  // Derived quantities.
  double omega() const { return shear_rate / gamma0; }
  double theta0_value() const { return theta0.value_or(defaults::theta0_rrs); }
  double density() const { return stokes / shear_rate; }   // rho from St = rho gdot a1^2 / eta0
  bool frictional() const { return mu > 0.0 && kt > 0.0; }   // tangential springs act (ForceModel)
  double time_step() const;             // dt or the integrator's default
  double step_stretch() const;          // dt_stretch or its default in os, 1 in the other protocols
  double strain_per_cycle() const;      // 4 gamma0 (os), 2 pi gamma0 (rs), 2 theta0 gamma0 (rrs), 1 (ss)
  double cycle_period() const;          // in time units

  // Throws InputError naming the field and its allowed range: each parameter's limits, then
  // the checks between fields.
  void validate() const;
};

// One parameter of the declaration, with the member it names.
template <class T>
struct SceneParameter {
  using type = T;
  std::string_view name;
  T Scene::*member;
  T default_value;
  Limits limits;
  std::string_view unit, flag, column;
  KeyRole role;
  std::string_view help;
};

// Calls visit(SceneParameter<T>) for every parameter, in the declaration's order.
template <class Visit>
void for_each_scene_parameter(Visit&& visit) {
#define SHEARFARM_SCENE_VISIT(type, name, default_value, limits, unit, flag, column, role, help) \
  visit(SceneParameter<type>{#name, &Scene::name, default_value, limits, unit, flag, column, role, help});
  SHEARFARM_SCENE_PARAMETERS(SHEARFARM_SCENE_VISIT)
#undef SHEARFARM_SCENE_VISIT
}

// A limit's value as the messages and docs print it: %g with the exponent's plus and leading
// zeros dropped (1e6, 0.7, 628.319).
std::string format_limit(double x);

// The time scales that bound the integrators' steps, for equal small spheres at the gap floor
// (docs/time-step.md "Default time steps"): default_time_step and the stability edges use them.
struct TimeScales {
  double xa_max;      // X^A(h_in) of two unit spheres, the 1/xi term
  double m_small;     // a small sphere's mass
  double t_lub;       // m_small / (2 X^A(h_in)): the closest pair's lubrication relaxation
  double t_contact;   // sqrt(m_small / (2 kn)): a contact's inertial mode
  double t_relax;     // X^A(h_in) / kn: a spring relaxing against the lubrication floor
};
TimeScales time_scales(const Scene& s);

// The default time step of each integrator (chosen from the dt study in docs/time-step.md).
double default_time_step(const Scene& s);
// The default stretch of the oscillatory steps near the reversals (docs/time-step.md): the
// implicit scheme's steps stretch, the others' stay fixed.
double default_dt_stretch(const Scene& s);

}  // namespace shearfarm
