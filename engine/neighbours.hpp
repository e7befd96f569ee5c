#pragma once
// Verlet pair list built from a cell list in the sheared (Lees-Edwards) lattice frame, correct
// for any strain vector; rebuilt only when relative motion since the last build could bring an
// unlisted pair inside the interaction range. Pairs are kept sorted by (i, j) so that the force
// sums do not depend on when the list was rebuilt (bitwise reproducible resumes).
#include <vector>

#include "engine/box.hpp"
#include "engine/state.hpp"

namespace shearfarm {

struct PairIndex {
  int i, j;
};

class NeighbourList {
 public:
  // range(i, j) = a_i + a_j + h_out: pairs interact below it. skin is added for the list.
  NeighbourList(double h_out, double skin, bool keep_springs);

  // Rebuilds if needed (or when forced); returns true when rebuilt.
  bool update(const State& s, bool force = false);
  const std::vector<PairIndex>& pairs() const { return pairs_; }
  std::vector<Vec3>& springs() { return springs_; }   // parallel to pairs() when friction is on
  const std::vector<Vec3>& springs() const { return springs_; }
  int rebuilds() const { return rebuilds_; }

  // Springs to and from the state's sorted (i, j, xi) form.
  void load_springs(const std::vector<TangentialSpring>& in);
  void store_springs(std::vector<TangentialSpring>& out) const;

  // All pairs closer than cutoff (surface gap < cutoff) by the cell method; for any use.
  static std::vector<PairIndex> pairs_within(const State& s, double gap_cutoff);

 private:
  void build(const State& s);
  double h_out_, skin_;
  bool keep_springs_;
  std::vector<PairIndex> pairs_;
  std::vector<Vec3> springs_;
  std::vector<Vec3> ref_nonaffine_;
  std::array<double, 2> ref_strain_{0, 0};
  double max_reach_ = 0;   // largest a_i + a_j + h_out + skin
  int rebuilds_ = 0;
  bool built_ = false;
};

}  // namespace shearfarm
