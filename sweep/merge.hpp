#pragma once
// `shearfarm merge`: shard databases (sweep/shard.hpp) folded into one results database. SQLite
// is never shared over a network filesystem (DESIGN.md §4): each shard writes its own file on
// its node, and the files are merged where the report runs.
//
// Every input is attached read-only and merged in one BEGIN IMMEDIATE transaction: its sweeps
// (matched to ones already merged by where and when they ran, new ones renumbered after them),
// runs with their results, cycles, msd and gofr rows, sweep_runs and convergence rows. A run in
// several inputs keeps its most finished row (done with results > failed > pending/running,
// ties to the one updated last, else to the one merged first); a run done in two with results
// that differ in any bit of any column is an error. Merging again changes nothing.
#include <filesystem>
#include <string>
#include <vector>

namespace shearfarm {

struct MergedInput {
  std::filesystem::path file;
  int runs = 0;          // runs in the input
  int added = 0;         // new to the output
  int replaced = 0;      // replaced a less finished row of the same run
  int sweeps_added = 0;
  int convergence_added = 0;
};

struct MergeSummary {
  std::vector<MergedInput> inputs;
  int runs = 0, done = 0, failed = 0, unfinished = 0;   // the output's runs afterwards
  // Per grid swept into the output: how many of its runs the output holds, e.g.
  // "grid paper: 249 of 249 runs, 249 done"; and warnings (runs of a grid in no input).
  std::vector<std::string> grids;
  std::vector<std::string> warnings;
};

// Throws InputError (a missing input, the output given as an input, no inputs), SchemaTooNew
// (the output is newer), std::runtime_error (an input of another schema version or not a
// shearfarm database, conflicting results, another process writing the output). Inputs before
// the one that failed stay merged.
MergeSummary merge_databases(const std::filesystem::path& out, const std::vector<std::filesystem::path>& inputs);

}  // namespace shearfarm
