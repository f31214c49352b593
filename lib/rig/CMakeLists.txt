find_package(embree 3 REQUIRED CONFIG)  # target: embree

fruitmesh_add_module(rig
  SOURCES
    src/all_sides.cpp
    src/camera.cpp
    src/dataset.cpp
    src/embree_scene.cpp
    src/maturity.cpp
    src/model_io.cpp
    src/noise.cpp
    src/pile.cpp
    src/render.cpp
    src/scene.cpp
    src/synthetic.cpp
    src/view_output.cpp
  PUBLIC fruitmesh::core
  PRIVATE embree nlohmann_json::nlohmann_json JPEG::JPEG
          $<BUILD_INTERFACE:fruitmesh::embree_bridge>)  # headers only, never installed
