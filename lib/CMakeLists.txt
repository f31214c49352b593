# One target per module, in dependency order (docs/architecture.md); a module links only those
# above it.
add_subdirectory(core)
add_subdirectory(cgal_bridge)
add_subdirectory(embree_bridge)
add_subdirectory(volume)
add_subdirectory(segment)
add_subdirectory(frame)
add_subdirectory(complete)
add_subdirectory(reconstruct)
add_subdirectory(pipeline)
add_subdirectory(weight)
add_subdirectory(grade)
add_subdirectory(register)
add_subdirectory(rig)
add_subdirectory(report)

