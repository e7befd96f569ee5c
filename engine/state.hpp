#pragma once
// The dynamical state of the particles: everything a checkpoint must hold besides the scene.
#include <array>
#include <cstdint>
#include <vector>

#include "engine/box.hpp"

namespace shearfarm {

// Tangential spring of one contact, owned by the contact law (DESIGN.md §1), i < j.
struct TangentialSpring {
  int i = 0, j = 0;
  Vec3 xi = Vec3::Zero();
};

struct State {
  Box box;
  std::vector<Vec3> pos;        // wrapped into [0, L)^3
  std::vector<Vec3> vel;        // lab-frame translational velocity
  std::vector<Vec3> spin;       // angular velocity
  std::vector<double> radius;
  // Unwrapped (continuous) position = pos + image_offset + image_z * (gamma_xz L, gamma_yz L, 0):
  // image_offset holds whole lattice translations, image_z the net number of z crossings, whose
  // Lees-Edwards offset follows the current strain.
  std::vector<Vec3> image_offset;
  std::vector<int> image_z;
  std::vector<Vec3> nonaffine;      // accumulated non-affine displacement (affine advection removed)
  std::vector<TangentialSpring> springs;   // sorted by (i, j); empty when frictionless
  double time = 0;              // time since the start of the current phase
  std::array<double, 2> strain{0, 0};      // total accumulated strain vector (gamma_xz, gamma_yz)

  int size() const { return static_cast<int>(pos.size()); }
  Vec3 unwrapped(int i) const {
    return pos[i] + image_offset[i] + image_z[i] * Vec3(strain[0] * box.L, strain[1] * box.L, 0.0);
  }
  // Applies the Lees-Edwards wrap to particle i after it moved; returns its z crossings and
  // shifts its velocity by the image velocity jump -k_z (g L) (paper eq. B.2d).
  int wrap_particle(int i, const std::array<double, 2>& rate);
  double solid_volume() const;
  double volume_fraction() const { return solid_volume() / box.volume(); }
};

// Particles at rest at the given positions (wrapped into the box), with every per-particle
// array sized: the one way to build a State by hand.
State state_at_rest(double L, std::vector<Vec3> pos, std::vector<double> radius);

// Bidisperse random non-overlapping state at volume fraction phi (DESIGN.md §1): radii 1 and
// radius_ratio, equal total volume of both species, so N_small/N_large = ratio^3 (N = 500 gives
// 366 small + 134 large, as in the paper authors' seeds). Seeded and reproducible.
State random_state(int particles, double phi, double radius_ratio, std::uint64_t seed);

// Number of small spheres for N particles with equal species volumes.
int small_count(int particles, double radius_ratio);

}  // namespace shearfarm
