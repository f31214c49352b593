find_package(TBB REQUIRED CONFIG)

# The end-to-end chain of paper 000 (segment, frame, complete, reconstruct, measure), its
# features, and the batch over a manifest's views. No weight model: estimate_fruit needs no
# OpenCV (docs/architecture.md).
fruitmesh_add_module(pipeline
  SOURCES
    src/batch.cpp
    src/estimate.cpp
    src/strategy.cpp
    src/features.cpp
  PUBLIC fruitmesh::segment fruitmesh::frame fruitmesh::complete fruitmesh::reconstruct
  PRIVATE TBB::tbb)
