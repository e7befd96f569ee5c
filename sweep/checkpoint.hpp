#pragma once
// Checkpoint files: an opaque payload (Simulation::save() bytes, or a pre-shear State) in a
// versioned, checksummed envelope, written atomically (temp file, fsync, rename, fsync of the
// directory), so that a reader sees either the previous complete file or the new one.
//
// Layout (little-endian): magic "SHFARMCK" | u32 format_version | u32 kind | u64 payload length |
// u64 XXH3_64(payload) | u64 XXH3_64(the 32 header bytes before it) | payload.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace shearfarm {

inline constexpr std::uint32_t checkpoint_format_version = 1;

enum class CheckpointKind : std::uint32_t { simulation = 1, preshear_state = 2 };

void write_checkpoint(const std::filesystem::path& file, CheckpointKind kind, std::string_view payload);

struct CheckpointRead {
  enum class Status { missing, ok, corrupt };
  Status status = Status::missing;
  std::string payload;
  std::string problem;   // why a corrupt file was rejected
  bool ok() const { return status == Status::ok; }
};

// Never throws for a damaged file: reports it as corrupt with the reason.
CheckpointRead read_checkpoint(const std::filesystem::path& file, CheckpointKind kind);

}  // namespace shearfarm
