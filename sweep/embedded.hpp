#pragma once
// Text files compiled into the binary at build time (sweep/embed_files.cmake): the schema
// migrations schema/NNN_*.sql and the shipped grids sweep/grids/*.toml.
#include <span>
#include <string_view>

namespace shearfarm {

struct EmbeddedFile {
  const char* name;   // file name without directory, e.g. "001_init.sql"
  const char* text;
};

std::span<const EmbeddedFile> embedded_schema();   // sorted by name, i.e. by version
std::span<const EmbeddedFile> embedded_grids();
const EmbeddedFile* find_embedded_grid(std::string_view name);   // "quick" or "quick.toml"

}  // namespace shearfarm
