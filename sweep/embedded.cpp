#include "sweep/embedded.hpp"

#include "sweep/embedded_files.hpp"   // generated in the build directory

namespace shearfarm {
namespace {

// The generated arrays end with a {nullptr, nullptr} sentinel (an array may not be empty).
template <std::size_t n>
std::span<const EmbeddedFile> without_sentinel(const EmbeddedFile (&files)[n]) {
  return {files, n - 1};
}

}  // namespace

std::span<const EmbeddedFile> embedded_schema() { return without_sentinel(embedded_data::schema); }
std::span<const EmbeddedFile> embedded_grids() { return without_sentinel(embedded_data::grids); }

const EmbeddedFile* find_embedded_grid(std::string_view name) {
  for (const EmbeddedFile& f : embedded_grids()) {
    const std::string_view file = f.name;
    if (file == name || (file.size() == name.size() + 5 && file.starts_with(name) && file.ends_with(".toml")))
      return &f;
  }
  return nullptr;
}

}  // namespace shearfarm
