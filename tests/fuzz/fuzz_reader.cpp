// libFuzzer entry point for one reader, named at compile time by FRUITMESH_FUZZ_TARGET, an
// entry of fuzz_parsers.hpp's kFuzzTargets (tests/fuzz/CMakeLists.txt builds one target per
// reader; scripts/run-fuzz.sh runs them).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fruitmesh/core/error.hpp"
#include "fuzz_parsers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto parse = fruitmesh::fuzz::fuzz_target(FRUITMESH_FUZZ_TARGET).parse;
  try {
    parse(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const fruitmesh::Error&) {
    // Refusing bad input with an Error is the contract.
  }
  return 0;
}
