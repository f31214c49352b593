fruitmesh_add_module(segment
  SOURCES src/clusters.cpp src/coverage.cpp src/outliers.cpp src/plane.cpp src/segment.cpp
          src/veil.cpp
  PUBLIC fruitmesh::core)
