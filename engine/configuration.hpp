#pragma once
// Particle configurations as text. shearfarm's format (README "Configuration files"):
//   lines starting with '#' are comments;
//   the first other line holds the box lengths "Lx Ly Lz" (cubic: all equal);
//   then one line per particle, "x y z radius".
// The HLGD seed format of the paper authors' code (shared/data/hlgd-seeds/README.md) is also
// read: header "# np1 np2 vf lx ly lz vf1 vf2 disp", its values, then "x y z species" lines
// (species 1: radius 1, species 2: radius_ratio).
#include <iosfwd>
#include <string>

#include "engine/constants.hpp"
#include "engine/state.hpp"

namespace shearfarm {

// Throws InputError with the line number on malformed input or overlapping particles.
State read_configuration(std::istream& in, double radius_ratio = defaults::radius_ratio);
void write_configuration(std::ostream& out, const State& s);

}  // namespace shearfarm
