# Header-only glue between fruitmesh::Mesh and CGAL::Surface_mesh, private to the modules that
# use CGAL. Only an include path: each user links CGAL::CGAL itself.
add_library(fruitmesh_cgal_bridge INTERFACE)
add_library(fruitmesh::cgal_bridge ALIAS fruitmesh_cgal_bridge)
target_include_directories(fruitmesh_cgal_bridge INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
