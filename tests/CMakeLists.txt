include(GoogleTest)

# One test executable per suite file; paths the tests need are compile definitions.
function(fruitmesh_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FRUITMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FRUITMESH_CLI="$<TARGET_FILE:fruitmesh>")
  fruitmesh_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

fruitmesh_add_test(test_core
  SOURCES core/test_cloud_io.cpp core/test_mesh_io.cpp core/test_depth_image.cpp
          core/test_mesh_topology.cpp core/test_file_io.cpp core/test_primitives.cpp
          core/test_kdtree.cpp core/test_normals.cpp core/test_voxel.cpp core/test_png.cpp
          core/test_intrinsics.cpp core/test_distance_transform.cpp core/test_rest.cpp
  LIBS fruitmesh::core)
fruitmesh_add_test(test_fuzz_corpus
  SOURCES fuzz/test_fuzz_corpus.cpp
  LIBS fruitmesh::core fruitmesh::register)
fruitmesh_add_test(test_volume
  SOURCES volume/test_exact_volume.cpp volume/test_tetgen_volume.cpp volume/test_ray_volume.cpp volume/test_mesh_repair.cpp volume/test_audit.cpp
  LIBS fruitmesh::volume)
fruitmesh_add_test(test_segment
  SOURCES segment/test_plane.cpp segment/test_outliers.cpp segment/test_clusters.cpp
          segment/test_segment.cpp segment/test_veil.cpp segment/test_frame_segment.cpp
          segment/test_coverage.cpp
  LIBS fruitmesh::segment)
fruitmesh_add_test(test_frame
  SOURCES frame/test_fruit_frame.cpp
  LIBS fruitmesh::frame)
fruitmesh_add_test(test_complete
  SOURCES complete/test_mirror.cpp complete/test_revolution.cpp
  LIBS fruitmesh::complete)
fruitmesh_add_test(test_cli
  SOURCES cli/test_cli.cpp cli/test_grade_cli.cpp cli/test_scale_cli.cpp cli/test_report_cli.cpp
    cli/test_fault_cli.cpp
  LIBS fruitmesh::core)
add_dependencies(test_cli fruitmesh)
fruitmesh_add_test(test_report
  SOURCES report/test_render.cpp
  LIBS fruitmesh::report)
fruitmesh_add_test(test_reconstruct
  SOURCES reconstruct/test_convex_hull.cpp reconstruct/test_surface.cpp
  LIBS fruitmesh::reconstruct fruitmesh::volume)
fruitmesh_add_test(test_pipeline
  SOURCES pipeline/test_estimate.cpp pipeline/test_batch.cpp pipeline/test_standing.cpp
  LIBS fruitmesh::pipeline fruitmesh::weight fruitmesh::rig)
fruitmesh_add_test(test_weight
  SOURCES weight/test_models.cpp
  LIBS fruitmesh::weight)
fruitmesh_add_test(test_register
  SOURCES register/test_register.cpp
  LIBS fruitmesh::register fruitmesh::rig nlohmann_json::nlohmann_json)
add_dependencies(test_register fruitmesh)
fruitmesh_add_test(test_rig
  SOURCES rig/test_render.cpp rig/test_noise.cpp rig/test_view_output.cpp rig/test_scene.cpp
          rig/test_synthetic.cpp rig/test_model_io.cpp rig/test_scan.cpp rig/test_all_sides.cpp
  LIBS fruitmesh::rig fruitmesh::volume nlohmann_json::nlohmann_json)
add_dependencies(test_rig fruitmesh)
fruitmesh_add_test(test_grade
  SOURCES grade/test_shape.cpp grade/test_image.cpp grade/test_colour.cpp grade/test_maturity.cpp
          grade/test_sorting.cpp
  LIBS fruitmesh::grade opencv_imgproc)

# The installed CMake package, used by examples/downstream (docs/architecture.md).
add_subdirectory(package)

# Every C++ source formatted by the repository's .clang-format (docs/testing.md): clang-format
# 14 in dry-run mode fails on the first file it would change. scripts/install-deps.sh installs
# it, so the test is always there.
find_program(FRUITMESH_CLANG_FORMAT NAMES clang-format-14 clang-format REQUIRED)
file(GLOB_RECURSE FRUITMESH_FORMATTED_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/lib/*.cpp ${PROJECT_SOURCE_DIR}/lib/*.hpp
  ${PROJECT_SOURCE_DIR}/apps/*.cpp ${PROJECT_SOURCE_DIR}/apps/*.hpp
  ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.hpp
  ${PROJECT_SOURCE_DIR}/python/*.cpp ${PROJECT_SOURCE_DIR}/python/*.hpp
  ${PROJECT_SOURCE_DIR}/bench/*.cpp ${PROJECT_SOURCE_DIR}/examples/*.cpp)
add_test(NAME format.clang_format
  COMMAND ${FRUITMESH_CLANG_FORMAT} --dry-run --Werror ${FRUITMESH_FORMATTED_SOURCES}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
