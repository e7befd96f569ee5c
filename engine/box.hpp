#pragma once
// Cubic periodic box with Lees-Edwards images in z, shifted in x and y by the accumulated
// strain vector (gamma_xz, gamma_yz) (DESIGN.md §1-2; paper appendix B, eqs. for OS and RS).
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace shearfarm {

using Vec3 = Eigen::Vector3d;

struct Box {
  double L = 1.0;         // edge length, cubic
  double shift_x = 0.0;   // Lees-Edwards offset of the upper image in x, reduced to [-L/2, L/2)
  double shift_y = 0.0;   // same in y

  // The offsets follow the accumulated strain: shift = mod(gamma * L, L), centred.
  void set_strain(double gamma_xz, double gamma_yz) {
    shift_x = centred(gamma_xz * L);
    shift_y = centred(gamma_yz * L);
  }
  double centred(double s) const { return s - L * std::floor(s / L + 0.5); }

  // Minimum-image separation r_j - r_i. k_z receives the number of z images subtracted: the
  // image of j used sits at r_j - k_z (shift_x, shift_y, L) and moves with u_j - k_z (g L).
  // Exact whenever the true minimum distance is below L/2.
  Vec3 min_image(const Vec3& ri, const Vec3& rj, int& k_z) const {
    Vec3 r = rj - ri;
    const double kz = std::nearbyint(r.z() / L);
    r.x() -= kz * shift_x;
    r.y() -= kz * shift_y;
    r.z() -= kz * L;
    r.x() -= L * std::nearbyint(r.x() / L);
    r.y() -= L * std::nearbyint(r.y() / L);
    k_z = static_cast<int>(kz);
    return r;
  }

  // Brings r back into [0, L)^3 applying the Lees-Edwards rule when z leaves the box. Returns the
  // number of z crossings (+1 upward); offset receives what was subtracted from r.
  int wrap(Vec3& r, Vec3& offset) const {
    offset.setZero();
    const double kz = std::floor(r.z() / L);
    if (kz != 0.0) {
      offset = Vec3(kz * shift_x, kz * shift_y, kz * L);
      r -= offset;
    }
    const double kx = std::floor(r.x() / L), ky = std::floor(r.y() / L);
    offset.x() += kx * L;
    offset.y() += ky * L;
    r.x() -= kx * L;
    r.y() -= ky * L;
    // Guard the half-open interval against round-off (r = L after subtraction).
    for (int d = 0; d < 3; ++d)
      if (r[d] >= L) { r[d] -= L; offset[d] += L; }
    return static_cast<int>(kz);
  }

  double volume() const { return L * L * L; }
};

}  // namespace shearfarm
