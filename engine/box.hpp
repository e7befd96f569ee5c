#pragma once
// Cubic periodic box with Lees-Edwards images in z, shifted in x and y by the accumulated
// strain vector (gamma_xz, gamma_yz) (DESIGN.md §1-2; paper appendix B, eqs. for OS and RS).
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace shearfarm {

using Vec3 = Eigen::Vector3d;

// A Vec3 array's 3N components as one flat array (x0, y0, z0, x1, ...), for loops over the
// components that vectorise.
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are read as flat arrays of components");
inline double* flat(std::vector<Vec3>& v) { return reinterpret_cast<double*>(v.data()); }
inline const double* flat(const std::vector<Vec3>& v) { return reinterpret_cast<const double*>(v.data()); }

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
    k_z = static_cast<int>(reduce_to_min_image(r.x(), r.y(), r.z()));
    return r;
  }
  // The same on a separation's components, in place, returning k_z as a double: plain scalar
  // operations, so that a loop over arrays of separations vectorises with the same bits.
  double reduce_to_min_image(double& x, double& y, double& z) const {
    const double inv = 1.0 / L;
    const double kz = nearest(z * inv);
    x -= kz * shift_x;
    y -= kz * shift_y;
    z -= kz * L;
    x -= L * nearest(x * inv);
    y -= L * nearest(y * inv);
    return kz;
  }

  // Nearest integer (as a double) of |x| < 2^51 in two additions: adding and subtracting 1.5 2^52
  // rounds to nearest in the current (default) rounding mode. Branch-free and inline on every
  // x86-64, where nearbyint needs SSE4.1. Relies on IEEE arithmetic (no -ffast-math).
  static double nearest(double x) {
    constexpr double magic = 6755399441055744.0;
    return (x + magic) - magic;
  }

  // Whether r lies in [0, L)^3, where wrap leaves it alone.
  bool inside(const Vec3& r) const {
    return r.x() >= 0.0 && r.x() < L && r.y() >= 0.0 && r.y() < L && r.z() >= 0.0 && r.z() < L;
  }

  // Brings r back into [0, L)^3 applying the Lees-Edwards rule when z leaves the box. Returns the
  // number of z crossings (+1 upward); offset receives what was subtracted from r.
  int wrap(Vec3& r, Vec3& offset) const {
    offset.setZero();
    if (inside(r)) return 0;
    int kz = static_cast<int>(std::floor(r.z() / L));
    double z = r.z() - kz * L;
    // Round-off can leave z = L (from a tiny negative z): count that as one more image.
    if (z >= L) { z -= L; ++kz; }
    if (kz != 0) {
      offset = Vec3(kz * shift_x, kz * shift_y, kz * L);
      r.x() -= offset.x();
      r.y() -= offset.y();
    }
    r.z() = z;   // the tiny negative z of the round-off case is itself an image of 0
    for (int d = 0; d < 2; ++d) {
      double k = std::floor(r[d] / L);
      double v = r[d] - k * L;
      if (v >= L) { v -= L; k += 1.0; }
      offset[d] += k * L;
      r[d] = v;
    }
    return kz;
  }

  double volume() const { return L * L * L; }
};

}  // namespace shearfarm
