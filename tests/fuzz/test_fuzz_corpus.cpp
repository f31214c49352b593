// Every file of the fuzz corpus (tests/fuzz/corpus/<target>/, kept by scripts/run-fuzz.sh:
// the seeds, every input that reached new code, and every crash once found) through the
// parser it was found with, in an ordinary build: each must parse or throw fruitmesh::Error.
// A crash the fuzzer finds becomes a file here, and so a failing test until it is fixed.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fruitmesh/core/error.hpp"
#include "fuzz/fuzz_parsers.hpp"

namespace fruitmesh {
namespace {

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class FuzzCorpus : public ::testing::TestWithParam<std::size_t> {};

TEST_P(FuzzCorpus, EveryFileParsesOrIsRefusedWithAnError) {
  const std::string_view target = fuzz::kFuzzTargets[GetParam()];
  const std::filesystem::path dir =
      std::filesystem::path(FRUITMESH_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / target;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir << " is missing";
  std::size_t files = 0, parsed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const std::string bytes = slurp(entry.path());
    try {
      fuzz::parse_input(GetParam(), bytes);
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

INSTANTIATE_TEST_SUITE_P(Readers, FuzzCorpus,
                         ::testing::Range<std::size_t>(0, fuzz::kFuzzTargets.size()),
                         [](const ::testing::TestParamInfo<std::size_t>& target) {
                           return std::string(fuzz::kFuzzTargets[target.param]);
                         });

}  // namespace
}  // namespace fruitmesh
