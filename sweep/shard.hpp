#pragma once
// Shards of a sweep (DESIGN.md §4): beyond one machine a grid is split into N shards, shard K
// (0..N-1) run by one job of a SLURM array into its own database, merged afterwards.
//
// A run's shard is a pure function of its keys, never of its position in the grid: the 16 hex
// digits of a key read as a 64-bit number, modulo N. Reordering or extending a grid moves no
// existing run to another shard. By default the key is the run's pre-shear key, so that every
// run starting from the same pre-shear state lands in the same shard and the pre-shear is
// computed once in all; runs without a pre-shear use their run key. With fewer pre-shear groups
// than shards that leaves shards idle: `by run` spreads the runs evenly instead, at the price
// of each shard computing the pre-shears its runs need.
#include <optional>
#include <string>
#include <string_view>

#include "sweep/planned_run.hpp"

namespace shearfarm {

enum class ShardBy { preshear, run };

struct Shard {
  long long index = 0;   // K, 0 <= K < count
  long long count = 1;   // N
  ShardBy by = ShardBy::preshear;

  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }   // "K/N"
};

// "K/N" (whole numbers, 0 <= K < N), or "slurm": K and N from the job array's environment
// (SLURM_ARRAY_TASK_ID minus SLURM_ARRAY_TASK_MIN, over SLURM_ARRAY_TASK_STEP, and
// SLURM_ARRAY_TASK_COUNT), for an array that is the whole sweep (a resubmitted subset such as
// --array=3,7 must give K/N). Throws InputError naming --shard and what is allowed.
Shard parse_shard(std::string_view text, ShardBy by = ShardBy::preshear);

// "preshear" or "run"; throws InputError naming --shard-by.
ShardBy parse_shard_by(std::string_view text);
const char* to_string(ShardBy by);

// The key a run is assigned by, and the shard (0..count-1) it falls in.
const std::string& shard_key(const PlannedRun& run, ShardBy by);
long long shard_of(const PlannedRun& run, long long count, ShardBy by);
inline bool in_shard(const PlannedRun& run, const Shard& s) { return shard_of(run, s.count, s.by) == s.index; }

}  // namespace shearfarm
