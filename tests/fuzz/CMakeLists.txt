# One libFuzzer target per folder of tests/fuzz/corpus, each the reader of fuzz_parsers.hpp's
# kFuzzTargets by that name (the replay test checks that every reader has its folder);
# scripts/run-fuzz.sh builds and runs them.
file(GLOB FRUITMESH_FUZZ_CORPORA LIST_DIRECTORIES true CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*)
add_custom_target(fuzz_targets)
foreach(corpus IN LISTS FRUITMESH_FUZZ_CORPORA)
  get_filename_component(reader ${corpus} NAME)
  add_executable(fuzz_${reader} fuzz_reader.cpp)
  target_compile_definitions(fuzz_${reader} PRIVATE FRUITMESH_FUZZ_TARGET="${reader}")
  target_link_libraries(fuzz_${reader} PRIVATE fruitmesh::core fruitmesh::register)
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  fruitmesh_set_warnings(fuzz_${reader})
  add_dependencies(fuzz_targets fuzz_${reader})
endforeach()
