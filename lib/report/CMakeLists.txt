# Self-contained HTML reports (inline SVG plots, sortable tables, no network) of batch results,
# compare and register JSON.
fruitmesh_add_module(report
  SOURCES
    src/svg.cpp
    src/report.cpp
    src/render.cpp
  PUBLIC fruitmesh::weight nlohmann_json::nlohmann_json)
