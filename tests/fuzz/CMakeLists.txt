# One libFuzzer target per reader of fuzz_parsers.hpp's kFuzzTargets, in that order;
# scripts/run-fuzz.sh builds and runs them.
set(FRUITMESH_FUZZ_READERS ply_cloud pcd xyz xyzn ply_mesh obj off stl depth_png label_png
    color_png intrinsics manifest)
set(index 0)
foreach(reader IN LISTS FRUITMESH_FUZZ_READERS)
  add_executable(fuzz_${reader} fuzz_reader.cpp)
  target_compile_definitions(fuzz_${reader} PRIVATE FRUITMESH_FUZZ_READER=${index})
  target_link_libraries(fuzz_${reader} PRIVATE fruitmesh::core)
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  fruitmesh_set_warnings(fuzz_${reader})
  math(EXPR index "${index} + 1")
endforeach()
add_custom_target(fuzz_targets)
foreach(reader IN LISTS FRUITMESH_FUZZ_READERS)
  add_dependencies(fuzz_targets fuzz_${reader})
endforeach()
