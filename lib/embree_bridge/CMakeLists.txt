# Header-only glue between fruitmesh's mesh and rays and Embree's C API, private to the modules
# that use Embree (rig, volume). Only an include path: each user links embree itself.
add_library(fruitmesh_embree_bridge INTERFACE)
add_library(fruitmesh::embree_bridge ALIAS fruitmesh_embree_bridge)
target_include_directories(fruitmesh_embree_bridge INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
