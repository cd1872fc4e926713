// Replays the fuzz targets' seeds and every input the fuzzer once found a
// problem with (tests/fuzz/regressions/<target>/), in the ordinary and the
// sanitized builds: a reader that crashes, throws anything but InputError
// or trips a sanitizer on one of them fails here (RunInput aborts).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "fuzz/fuzz_targets.h"

namespace fs = std::filesystem;

namespace {

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<fs::path> Seeds(const mobman::fuzz::Target& t) {
  std::vector<fs::path> out;
  std::stringstream list(t.seeds);
  for (std::string s; std::getline(list, s, ';');) out.push_back(fs::path(MOBMAN_SOURCE_DIR) / s);
  return out;
}

bool Feed(const mobman::fuzz::Target& t, const std::string& bytes) {
  return mobman::fuzz::RunInput(t, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

class FuzzReplay : public ::testing::TestWithParam<std::string> {};

// The project's own files are valid input for their reader.
TEST_P(FuzzReplay, SeedsAreAccepted) {
  const auto* t = mobman::fuzz::FindTarget(GetParam());
  ASSERT_NE(t, nullptr);
  for (const fs::path& seed : Seeds(*t)) {
    ASSERT_TRUE(fs::exists(seed)) << seed;
    EXPECT_TRUE(Feed(*t, Bytes(seed))) << seed << " was rejected";
  }
}

// A file cut short (an interrupted copy or download) is rejected cleanly or
// still valid; never a crash. 32 cuts per seed, the empty file included.
TEST_P(FuzzReplay, TruncatedSeedsAreHandled) {
  const auto* t = mobman::fuzz::FindTarget(GetParam());
  ASSERT_NE(t, nullptr);
  for (const fs::path& seed : Seeds(*t)) {
    const std::string bytes = Bytes(seed);
    for (size_t k = 0; k < 32; ++k) Feed(*t, bytes.substr(0, bytes.size() * k / 32));
  }
}

std::vector<std::string> TargetNames() {
  std::vector<std::string> names;
  for (const auto& t : mobman::fuzz::Targets()) names.push_back(t.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzReplay, ::testing::ValuesIn(TargetNames()),
                         [](const auto& p) { return p.param; });

// Every input a fuzzing campaign found a crash, hang or leak with
// (tests/fuzz/regressions/<target>/<what it found>): handled now.
TEST(FuzzRegressions, EveryFoundInputIsHandled) {
  const fs::path root = fs::path(MOBMAN_SOURCE_DIR) / "tests/fuzz/regressions";
  ASSERT_TRUE(fs::is_directory(root)) << root;
  int n = 0;
  for (const auto& dir : fs::directory_iterator(root)) {
    if (!dir.is_directory()) continue;
    const auto* t = mobman::fuzz::FindTarget(dir.path().filename().string());
    ASSERT_NE(t, nullptr) << dir.path() << " is not named after a fuzz target";
    for (const auto& e : fs::directory_iterator(dir.path())) {
      SCOPED_TRACE(e.path().string());
      Feed(*t, Bytes(e.path()));
      ++n;
    }
  }
  EXPECT_GT(n, 0) << "no regression inputs under " << root;
}

}  // namespace
