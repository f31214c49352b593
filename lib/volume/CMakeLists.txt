# GMP through find_library: a pkg-config prefix named GMP would break CGAL's configure.
find_library(FRUITMESH_GMP_LIBRARY gmp REQUIRED)
find_library(FRUITMESH_GMPXX_LIBRARY gmpxx REQUIRED)
find_path(FRUITMESH_GMPXX_INCLUDE_DIR gmpxx.h REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(embree 3 REQUIRED CONFIG)  # target: embree
# TetGen ships no CMake config; TETLIBRARY makes its failures exceptions instead of exit().
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY tet REQUIRED)

fruitmesh_add_module(volume
  SOURCES
    src/audit.cpp
    src/exact_volume.cpp
    src/mesh_repair.cpp
    src/ray_volume.cpp
    src/tetgen_volume.cpp
  PUBLIC fruitmesh::core
  PRIVATE ${FRUITMESH_GMPXX_LIBRARY} ${FRUITMESH_GMP_LIBRARY} CGAL::CGAL embree ${TETGEN_LIBRARY}
          $<BUILD_INTERFACE:fruitmesh::cgal_bridge>  # headers only, never installed
          $<BUILD_INTERFACE:fruitmesh::embree_bridge>)
target_include_directories(fruitmesh_volume PRIVATE ${FRUITMESH_GMPXX_INCLUDE_DIR}
                                                    ${TETGEN_INCLUDE_DIR})
target_compile_definitions(fruitmesh_volume PRIVATE TETLIBRARY)
