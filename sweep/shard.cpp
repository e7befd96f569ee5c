#include "sweep/shard.hpp"

#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "engine/scene.hpp"

namespace shearfarm {
namespace {

constexpr const char* shard_usage =
    "expected K/N with whole numbers 0 <= K < N (shard K of N, counted from 0, e.g. 0/16 ... 15/16), or 'slurm'";

// A whole number >= 0, all of `text`; nullopt otherwise (signs, spaces, fractions, overflow).
std::optional<long long> whole_number(std::string_view text) {
  long long v = 0;
  if (text.empty() || text.front() < '0' || text.front() > '9') return std::nullopt;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

// A SLURM array variable as a whole number; `fallback` when unset (nullopt: required).
long long slurm_variable(const char* name, std::optional<long long> fallback) {
  const char* value = std::getenv(name);
  if (!value || !*value) {
    if (fallback) return *fallback;
    throw InputError(fmt::format("--shard slurm: {} is not set (not inside a SLURM job array? submit with "
                                 "sbatch --array=0-15, or give --shard K/N)",
                                 name));
  }
  const auto v = whole_number(value);
  if (!v) throw InputError(fmt::format("--shard slurm: {}='{}' is not a whole number", name, value));
  return *v;
}

Shard slurm_shard(ShardBy by) {
  const long long id = slurm_variable("SLURM_ARRAY_TASK_ID", std::nullopt);
  const long long count = slurm_variable("SLURM_ARRAY_TASK_COUNT", std::nullopt);
  const long long min = slurm_variable("SLURM_ARRAY_TASK_MIN", 0);
  const long long step = slurm_variable("SLURM_ARRAY_TASK_STEP", 1);
  const long long max = slurm_variable("SLURM_ARRAY_TASK_MAX", min + (count - 1) * step);
  if (count < 1) throw InputError(fmt::format("--shard slurm: SLURM_ARRAY_TASK_COUNT={} is not a number of shards", count));
  // --array=0-15 gives K = ID; --array=1-16 and --array=0-30:2 are renumbered from 0 too.
  if (step < 1 || id < min || (id - min) % step != 0 || (id - min) / step >= count || max != min + (count - 1) * step)
    throw InputError(fmt::format(
        "--shard slurm: SLURM_ARRAY_TASK_ID={} does not give a shard in 0..{} (SLURM_ARRAY_TASK_MIN={}, "
        "SLURM_ARRAY_TASK_MAX={}, SLURM_ARRAY_TASK_STEP={}, SLURM_ARRAY_TASK_COUNT={}); 'slurm' needs the whole "
        "sweep as one evenly spaced array such as --array=0-{}: for a subset of the shards give --shard K/N",
        id, count - 1, min, max, step, count, count - 1));
  return {(id - min) / step, count, by};
}

}  // namespace

Shard parse_shard(std::string_view text, ShardBy by) {
  if (text == "slurm") return slurm_shard(by);
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos) throw InputError(fmt::format("--shard {}: {}", text, shard_usage));
  const auto k = whole_number(text.substr(0, slash)), n = whole_number(text.substr(slash + 1));
  if (!k || !n) throw InputError(fmt::format("--shard {}: {}", text, shard_usage));
  if (*n < 1) throw InputError(fmt::format("--shard {}: the number of shards N must be at least 1", text));
  if (*k >= *n)
    throw InputError(fmt::format("--shard {}: K must be in 0..{} for N = {} (shards are counted from 0)", text,
                                 *n - 1, *n));
  return {*k, *n, by};
}

ShardBy parse_shard_by(std::string_view text) {
  if (text == "preshear") return ShardBy::preshear;
  if (text == "run") return ShardBy::run;
  throw InputError(fmt::format("--shard-by {}: expected 'preshear' (runs sharing a pre-shear state together, "
                               "the default) or 'run' (runs spread evenly by run key)",
                               text));
}

const char* to_string(ShardBy by) { return by == ShardBy::preshear ? "preshear" : "run"; }

const std::string& shard_key(const PlannedRun& run, ShardBy by) {
  return by == ShardBy::preshear && !run.preshear_key.empty() ? run.preshear_key : run.key;
}

long long shard_of(const PlannedRun& run, long long count, ShardBy by) {
  const std::string& key = shard_key(run, by);
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(key.data(), key.data() + key.size(), value, 16);
  if (ec != std::errc() || end != key.data() + key.size())
    throw std::logic_error("shard_of: key is not hexadecimal: " + key);
  return static_cast<long long>(value % static_cast<std::uint64_t>(count));
}

}  // namespace shearfarm
