#pragma once
// The scene parameters, each declared once: SHEARFARM_SCENE_PARAMETERS below. Scene's members
// (engine/scene.hpp), its validation, its checkpoint bytes (engine/simulation.cpp), its JSON and
// run keys (sweep/scene_io.cpp), the runs table's columns (sweep/database.cpp), the command-line
// flags (app/scene_options.cpp) and docs/parameters.md (`shearfarm params --markdown`) all derive
// from it.
#include <limits>
#include <string>
#include <string_view>

#include "engine/constants.hpp"

namespace shearfarm {

// The allowed values of a numeric parameter: an interval whose ends may be open or infinite.
struct Limits {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true, hi_open = true;

  bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
  bool bounded() const { return lo > -std::numeric_limits<double>::infinity() || hi < std::numeric_limits<double>::infinity(); }
  // "0 < phi < 0.7", "dt > 0", "" when unbounded.
  std::string describe(std::string_view name) const;
};

namespace limits {
inline constexpr double inf = std::numeric_limits<double>::infinity();
inline constexpr Limits any{};                                                     // non-numeric
constexpr Limits open(double lo, double hi) { return {lo, hi, true, true}; }        // (lo, hi)
constexpr Limits closed(double lo, double hi) { return {lo, hi, false, false}; }    // [lo, hi]
constexpr Limits above_to(double lo, double hi) { return {lo, hi, true, false}; }   // (lo, hi]
constexpr Limits above(double lo) { return {lo, inf, true, true}; }                 // (lo, inf)
constexpr Limits at_least(double lo) { return {lo, inf, false, true}; }             // [lo, inf)
}  // namespace limits

// Which keys a parameter enters (sweep/scene_io.hpp). Every parameter names its run; those of
// the pre-shear state (the initial packing and the physics) also name the pre-shear a run
// starts from, which runs differing only in their measurement share. A state parameter added
// after the keys were frozen (state_unless_default) enters them only away from its default, so
// that every run from before it keeps its key.
enum class KeyRole { state, measurement, state_unless_default };

// The declaration: X(type, name, default, limits, unit, flag, runs column, key role, help).
// - limits: checked by Scene::validate() and when a grid or JSON sets the field; Scene::validate()
//   adds the checks between fields (theta0 only in rrs, h_in < h_out, min_strain <= strain, ...).
// - flag: the command-line flag of `shearfarm run` ("--no-x" for a flag that clears a bool).
// - runs column: the column of the runs table (schema/001_init.sql) holding the canonical value,
//   "" for none.
// - The order is that of the scene's bytes in a simulation checkpoint (engine/simulation.cpp):
//   add a parameter at the end, and raise its save_version. A new parameter also enters every
//   scene's canonical parameters, and so changes every run key (tests/test_run_keys.cpp), unless
//   its role is state_unless_default (and its bytes ride in an existing slot: normal_law's in
//   the integrator's, engine/simulation.cpp).
// Units: a1 = eta0 = rho = 1 (DESIGN.md §1); time in rho a1^2/eta0, stiffness in eta0^2/(rho a1).
#define SHEARFARM_SCENE_PARAMETERS(X)                                                                              \
  X(Protocol, protocol, Protocol::oscillatory, limits::any, "", "--protocol", "protocol", KeyRole::measurement,    \
    "Shear protocol: ss (steady), os (oscillatory), rs (rotary), rrs (reversible rotary)")                         \
  X(double, phi, 0.5, limits::open(0, 0.7), "", "--phi", "phi", KeyRole::state,                                    \
    "Solid volume fraction (the bidisperse random close packing is near 0.65)")                                    \
  X(double, mu, 0.0, limits::closed(0, 10), "", "--mu", "mu", KeyRole::state, "Coulomb friction coefficient mu_c") \
  X(double, gamma0, 1.0, limits::above_to(0, 1e4), "", "--gamma0", "gamma0", KeyRole::measurement,                 \
    "Strain amplitude (os, rs, rrs; ss does not use it)")                                                          \
  X(std::optional<double>, theta0, std::nullopt, limits::above_to(0, 200 * defaults::pi), "rad", "--theta0",       \
    "theta0", KeyRole::measurement, "RRS only: the angle the shear direction turns before it reverses; unset: pi") \
  X(int, particles, defaults::particles, limits::closed(2, 1e6), "", "--particles", "particles", KeyRole::state,   \
    "Number of particles, half the volume small (a1) and half large (a2)")                                         \
  X(std::uint64_t, seed, 1, limits::at_least(0), "", "--seed", "seed", KeyRole::state,                             \
    "Random seed of the initial packing")                                                                          \
  X(double, radius_ratio, defaults::radius_ratio, limits::closed(1, 10), "", "--radius-ratio", "radius_ratio",     \
    KeyRole::state, "Large over small radius a2/a1")                                                               \
  X(double, shear_rate, defaults::shear_rate, limits::above(0), "eta0/(rho a1^2)", "--shear-rate", "",             \
    KeyRole::state, "Shear-rate amplitude gdot = gamma0 omega")                                                    \
  X(double, stokes, defaults::stokes, limits::closed(0, 100), "", "--stokes", "stokes", KeyRole::state,            \
    "Stokes number St = rho gdot a1^2/eta0; 0 is the inertialess limit (integrator inertialess)")                  \
  X(double, kn, defaults::kn, limits::above(0), "eta0^2/(rho a1)", "--kn", "kn", KeyRole::state,                   \
    "Normal contact stiffness")                                                                                    \
  X(double, kt, defaults::kt_over_kn * defaults::kn, limits::at_least(0), "eta0^2/(rho a1)", "--kt", "kt",         \
    KeyRole::state, "Tangential contact stiffness (2/7 kn)")                                                       \
  X(double, h_in, defaults::h_in, limits::above(0), "a1", "--h-in", "h_in", KeyRole::state,                        \
    "Inner lubrication cutoff: the gap floor of the resistances; below h_out")                                     \
  X(double, h_out, defaults::h_out, limits::above_to(0, 2), "a1", "--h-out", "h_out", KeyRole::state,              \
    "Outer lubrication cutoff: pairs at larger gaps have no lubrication")                                          \
  X(double, preshear_strain, 0.0, limits::at_least(0), "", "--preshear-strain", "preshear_strain",                 \
    KeyRole::state, "Steady pre-shear strain from the random packing before measuring")                            \
  X(double, strain, 20.0, limits::above(0), "", "--strain", "max_strain", KeyRole::measurement,                    \
    "Measured strain after the pre-shear (the most, with target_error; at least the minimum cycles)")              \
  X(double, min_strain, 0.0, limits::at_least(0), "", "--min-strain", "min_strain", KeyRole::measurement,          \
    "Never stop for target_error before this measured strain; at most strain")                                     \
  X(std::optional<double>, target_error, std::nullopt, limits::open(0, 1), "", "--target-error", "target_error",   \
    KeyRole::measurement,                                                                                          \
    "Relative standard error of eta* to aim for: the run's length from a pilot estimate; unset: run strain")       \
  X(std::optional<double>, dt, std::nullopt, limits::above(0), "rho a1^2/eta0", "--dt", "dt", KeyRole::state,      \
    "Time step; unset: the integrator's default (docs/time-step.md)")                                              \
  X(std::optional<double>, dt_stretch, std::nullopt, limits::closed(1, 4), "", "--dt-stretch", "",                 \
    KeyRole::measurement,                                                                                          \
    "OS: how far a step stretches where the rate is low; unset: 2 implicit, 1 otherwise; 1 explicit")              \
  X(IntegratorKind, integrator, IntegratorKind::implicit, limits::any, "", "--integrator", "integrator",           \
    KeyRole::state, "The integrator: explicit (the reference), implicit (the default) or inertialess (St = 0)")    \
  X(bool, rotation, true, limits::any, "", "--no-rotation", "", KeyRole::state,                                    \
    "Rotational degrees of freedom; --no-rotation leaves them out")                                                \
  X(std::optional<std::string>, init_file, std::nullopt, limits::any, "", "--init", "", KeyRole::state,            \
    "Start from this configuration file instead of a random packing (sets particles and phi)")                     \
  X(NormalLaw, normal_law, NormalLaw::linear, limits::any, "", "--normal-law", "", KeyRole::state_unless_default,   \
    "Normal contact force: linear (kn delta, the paper's) or hertz (kn delta^3/2)")

}  // namespace shearfarm
