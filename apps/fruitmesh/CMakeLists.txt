add_executable(fruitmesh
  main.cpp
  cli_support.cpp
  cmd_audit.cpp
  cmd_convert.cpp
  cmd_scan.cpp
  cmd_estimate.cpp
  cmd_batch.cpp
  cmd_calibrate.cpp
  cmd_evaluate.cpp
  cmd_register.cpp
  cmd_reconstruct.cpp
  cmd_compare.cpp
  cmd_grade.cpp
  cmd_sort.cpp
  cmd_report.cpp)
target_link_libraries(fruitmesh PRIVATE
  fruitmesh::core fruitmesh::volume fruitmesh::rig fruitmesh::pipeline fruitmesh::weight fruitmesh::register fruitmesh::grade fruitmesh::report fruitmesh_process_memory CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(fruitmesh PRIVATE FRUITMESH_VERSION="${PROJECT_VERSION}")
fruitmesh_set_warnings(fruitmesh)
