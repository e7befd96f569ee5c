// Checkpoint files: atomic, versioned and checksummed; damage of any kind is detected.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "sweep/checkpoint.hpp"

using namespace shearfarm;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  std::string templ = (fs::temp_directory_path() / "shearfarm-ckpt-XXXXXX").string();
  REQUIRE(mkdtemp(templ.data()) != nullptr);
  return templ;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

std::string payload(std::size_t n) {
  std::mt19937 g(7);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(g());
  return s;
}

}  // namespace

TEST_CASE("a checkpoint round-trips its payload exactly and leaves no temporary file", "[checkpoint]") {
  const fs::path dir = temp_dir();
  const fs::path f = dir / "run.ckpt";
  const std::string bytes = payload(10000);
  write_checkpoint(f, CheckpointKind::simulation, bytes);
  const CheckpointRead r = read_checkpoint(f, CheckpointKind::simulation);
  REQUIRE(r.ok());
  CHECK(r.payload == bytes);
  // Overwriting replaces the whole file.
  write_checkpoint(f, CheckpointKind::simulation, "short");
  CHECK(read_checkpoint(f, CheckpointKind::simulation).payload == "short");
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  CHECK(files == 1);
  fs::remove_all(dir);
}

TEST_CASE("a missing checkpoint is reported as missing, not corrupt", "[checkpoint]") {
  const fs::path dir = temp_dir();
  CHECK(read_checkpoint(dir / "none.ckpt", CheckpointKind::simulation).status == CheckpointRead::Status::missing);
  fs::remove_all(dir);
}

TEST_CASE("every flipped byte and every truncation is detected", "[checkpoint]") {
  const fs::path dir = temp_dir();
  const fs::path f = dir / "run.ckpt";
  const std::string bytes = payload(300);
  write_checkpoint(f, CheckpointKind::simulation, bytes);
  const std::string good = read_all(f);
  REQUIRE(good.size() > bytes.size());

  for (std::size_t at = 0; at < good.size(); ++at) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    write_all(f, bad);
    const CheckpointRead r = read_checkpoint(f, CheckpointKind::simulation);
    INFO("byte " << at);
    REQUIRE(r.status == CheckpointRead::Status::corrupt);
    CHECK(!r.problem.empty());
  }
  for (std::size_t len : {std::size_t(0), std::size_t(5), std::size_t(40), good.size() / 2, good.size() - 1}) {
    write_all(f, good.substr(0, len));
    INFO("length " << len);
    CHECK(read_checkpoint(f, CheckpointKind::simulation).status == CheckpointRead::Status::corrupt);
  }
  write_all(f, good + "x");   // trailing garbage
  CHECK(read_checkpoint(f, CheckpointKind::simulation).status == CheckpointRead::Status::corrupt);
  fs::remove_all(dir);
}

TEST_CASE("a checkpoint of another kind is rejected", "[checkpoint]") {
  const fs::path dir = temp_dir();
  const fs::path f = dir / "x.state";
  write_checkpoint(f, CheckpointKind::preshear_state, "abc");
  const CheckpointRead r = read_checkpoint(f, CheckpointKind::simulation);
  CHECK(r.status == CheckpointRead::Status::corrupt);
  CHECK_THAT(r.problem, Catch::Contains("kind"));
  CHECK(read_checkpoint(f, CheckpointKind::preshear_state).ok());
  fs::remove_all(dir);
}
