fruitmesh_add_module(core
  SOURCES
    src/cloud_io.cpp
    src/dataset.cpp
    src/depth_image.cpp
    src/distance_transform.cpp
    src/error.cpp
    src/file_io.cpp
    src/intrinsics.cpp
    src/kdtree.cpp
    src/knn_grid.cpp
    src/mesh_io.cpp
    src/mesh_topology.cpp
    src/normals.cpp
    src/obj.cpp
    src/off.cpp
    src/pcd.cpp
    src/ply.cpp
    src/point_cloud.cpp
    src/png.cpp
    src/primitives.cpp
    src/rest.cpp
    src/stl.cpp
    src/voxel.cpp
    src/xyz.cpp
    src/yaml_subset.cpp
  PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json PNG::PNG ZLIB::ZLIB)
target_compile_features(fruitmesh_core PUBLIC cxx_std_20)
