// The short stability suite (sweep/stability.hpp): every stiff or extreme scene completes with
// finite results or stops with an error naming the quantity, the particle or pair, the step and
// the strain. The explicit scheme at the implicit scheme's (largest) default step must stop.
#include <catch2/catch.hpp>

#include <cmath>

#include "sweep/stability.hpp"

using namespace shearfarm;

TEST_CASE("stiff and extreme scenes complete or stop with a specific error", "[stability]") {
  for (const auto& c : stability_cases(false)) {
    const StabilityOutcome o = run_stability_case(c, 1.0);
    INFO(o.name << ": " << (o.completed ? "completed" : o.error));
    if (o.completed) {
      CHECK(o.steps > 0);
      CHECK(std::isfinite(o.strain));
    } else {
      const bool names_quantity = o.error.find("overlap") != std::string::npos ||
                                  o.error.find("non-finite") != std::string::npos ||
                                  o.error.find("solver") != std::string::npos;
      CHECK(names_quantity);
      CHECK(o.error.find("step") != std::string::npos);
      CHECK(o.error.find("strain") != std::string::npos);
    }
    if (o.name == "16 x default dt (inertialess)") CHECK(o.completed);
    if (o.name == "largest default dt, explicit") {
      CHECK_FALSE(o.completed);
      CHECK(o.error.find("particles") != std::string::npos);
    }
  }
}
