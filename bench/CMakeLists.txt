# Google Benchmark suites, one executable per module (find_package(benchmark) is in the top
# CMakeLists, under FRUITMESH_BUILD_BENCH).
add_executable(bench_rig bench_rig.cpp)
target_link_libraries(bench_rig PRIVATE fruitmesh::rig benchmark::benchmark)
target_compile_definitions(bench_rig PRIVATE
  FRUITMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fruitmesh_set_warnings(bench_rig)

add_executable(bench_pipeline bench_pipeline.cpp)
target_include_directories(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # analytic scan
target_link_libraries(bench_pipeline PRIVATE fruitmesh::pipeline fruitmesh_process_memory benchmark::benchmark)
fruitmesh_set_warnings(bench_pipeline)

add_executable(bench_volume bench_volume.cpp)
target_link_libraries(bench_volume PRIVATE fruitmesh::volume benchmark::benchmark)
target_compile_definitions(bench_volume PRIVATE
  FRUITMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fruitmesh_set_warnings(bench_volume)

add_executable(bench_register bench_register.cpp)
target_link_libraries(bench_register PRIVATE fruitmesh::register fruitmesh::rig fruitmesh_process_memory benchmark::benchmark)
target_compile_definitions(bench_register PRIVATE
  FRUITMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fruitmesh_set_warnings(bench_register)
