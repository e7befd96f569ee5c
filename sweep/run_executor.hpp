#pragma once
// One run of a sweep, start to finish, on the calling thread: resume from its checkpoint (or
// start from its shared pre-shear state), advance in slices, checkpoint every few cycles or
// seconds, stop cleanly on a signal, retry an unstable run with a halved dt, and hand the
// finished result to the database in one transaction.
#include <spdlog/logger.h>

#include "sweep/cost_model.hpp"
#include "sweep/database.hpp"
#include "sweep/grid.hpp"
#include "sweep/planned_run.hpp"
#include "sweep/preshear_store.hpp"
#include "sweep/progress.hpp"
#include "sweep/run_directory.hpp"

namespace shearfarm {

enum class RunEnd { done, failed, interrupted };

struct RunEnvironment {
  Database& db;
  PreshearStore& preshear;
  const RunDirectory& dir;
  const FarmSettings& farm;
  Progress& progress;
  spdlog::logger& log;
  CostModel cost;
};

// Never throws for a problem of the run itself (it is recorded as failed); database and file
// system errors propagate.
RunEnd execute_run(const PlannedRun& run, const RunState& known, RunEnvironment& env);

// The scene with its time step halved `halvings` times.
Scene with_halved_dt(const Scene& s, int halvings);

}  // namespace shearfarm
