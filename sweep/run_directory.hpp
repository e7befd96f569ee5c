#pragma once
// Where a sweep keeps its files, all next to the database FILE:
//   FILE.log                           the sweep log (spdlog)
//   FILE.lock                          held (flock) by the one sweep writing FILE
//   FILE.runs/<run_key>.ckpt           checkpoint of an unfinished run
//   FILE.runs/preshear-<key>.state     a finished pre-shear, shared by the runs starting from it
//   FILE.runs/preshear-<key>.ckpt      checkpoint of an unfinished pre-shear
//   FILE.runs/preshear-<key>.failed    why a pre-shear was unstable at its dt (text)
#include <filesystem>
#include <string>

namespace shearfarm {

struct RunDirectory {
  std::filesystem::path root;

  explicit RunDirectory(const std::filesystem::path& db) : root(db.string() + ".runs") {}

  std::filesystem::path checkpoint(const std::string& run_key) const { return root / (run_key + ".ckpt"); }
  std::filesystem::path preshear_state(const std::string& key) const { return root / ("preshear-" + key + ".state"); }
  std::filesystem::path preshear_checkpoint(const std::string& key) const { return root / ("preshear-" + key + ".ckpt"); }
  std::filesystem::path preshear_failure(const std::string& key) const { return root / ("preshear-" + key + ".failed"); }
};

inline std::filesystem::path log_file_for(const std::filesystem::path& db) { return db.string() + ".log"; }
inline std::filesystem::path lock_file_for(const std::filesystem::path& db) { return db.string() + ".lock"; }

}  // namespace shearfarm
