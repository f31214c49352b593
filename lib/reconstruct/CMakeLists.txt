find_package(CGAL 5.5 REQUIRED)
message(STATUS "fruitmesh: CGAL ${CGAL_VERSION} from ${CGAL_DIR}")
# Poisson's linear solver and hole fairing need it (docs/architecture.md); CGAL_DIR holds the
# module.
include(${CGAL_DIR}/CGAL_Eigen3_support.cmake)

# CGAL-heavy code stays in few translation units (docs/architecture.md: each costs a minute to
# compile):
# the hull; the Delaunay strategies (alpha shape, advancing front); the implicit ones (alpha
# wrap, Poisson). surface.cpp holds the height field and the checks, without CGAL.
fruitmesh_add_module(reconstruct
  SOURCES src/convex_hull.cpp src/surface.cpp src/surface_delaunay.cpp src/surface_implicit.cpp
  PUBLIC fruitmesh::core
  PRIVATE CGAL::CGAL CGAL::Eigen3_support
          $<BUILD_INTERFACE:fruitmesh::cgal_bridge>)  # headers only, never installed
# The hull's two uses of CGAL internals, compiled only for the CGAL series they were read in
# (src/convex_hull.cpp), can be turned off to build as on any other CGAL.
if(FRUITMESH_CGAL_PUBLIC_ONLY)
  target_compile_definitions(fruitmesh_reconstruct PRIVATE FRUITMESH_CGAL_PUBLIC_ONLY)
endif()
