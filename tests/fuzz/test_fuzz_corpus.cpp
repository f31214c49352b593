// Every file of the fuzz corpus (tests/fuzz/corpus/<target>/, kept by scripts/run-fuzz.sh:
// the seeds, every input that reached new code, and every crash once found) through the
// parser it was found with, in an ordinary build: each must parse or throw fruitmesh::Error.
// A crash the fuzzer finds becomes a file here, and so a failing test until it is fixed.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fuzz/fuzz_parsers.hpp"

namespace fruitmesh {
namespace {

class FuzzCorpus : public ::testing::TestWithParam<fuzz::FuzzTarget> {};

TEST_P(FuzzCorpus, EveryFileParsesOrIsRefusedWithAnError) {
  const fuzz::FuzzTarget& target = GetParam();
  const std::filesystem::path dir =
      std::filesystem::path(FRUITMESH_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / target.name;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir << " is missing";
  std::size_t files = 0, parsed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const MappedFile file(entry.path());
    try {
      target.parse(file.bytes());
      ++parsed;
    } catch (const Error&) {
      // refused with one clear error: the contract
    } catch (const std::exception& e) {
      ADD_FAILURE() << entry.path() << ": not a fruitmesh::Error: " << e.what();
    }
  }
  // The seeds are valid files: a corpus none of which parses has lost them.
  EXPECT_GT(files, 0u) << dir;
  EXPECT_GT(parsed, 0u) << dir << ": no file parses";
}

// The fuzz build makes one target per corpus folder (tests/fuzz/CMakeLists.txt).
TEST(FuzzCorpusFolders, EachNamesAReader) {
  const std::filesystem::path root =
      std::filesystem::path(FRUITMESH_SOURCE_DIR) / "tests" / "fuzz" / "corpus";
  for (const auto& entry : std::filesystem::directory_iterator(root)) {
    if (!entry.is_directory()) continue;
    EXPECT_NO_THROW(fuzz::fuzz_target(entry.path().filename().string())) << entry.path();
  }
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzCorpus, ::testing::ValuesIn(fuzz::kFuzzTargets),
                         [](const ::testing::TestParamInfo<fuzz::FuzzTarget>& target) {
                           return std::string(target.param.name);
                         });

}  // namespace
}  // namespace fruitmesh
