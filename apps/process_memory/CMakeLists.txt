# How the executables (the command line, the benchmarks) use memory: a process-wide policy, so it
# lives beside them and never in a library (docs/architecture.md, "Memory").
add_library(fruitmesh_process_memory STATIC process_memory.cpp)
target_include_directories(fruitmesh_process_memory PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(fruitmesh_process_memory PUBLIC cxx_std_20)
fruitmesh_set_warnings(fruitmesh_process_memory)
