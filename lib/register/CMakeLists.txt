find_package(TBB REQUIRED CONFIG)

fruitmesh_add_module(register
  SOURCES src/features.cpp src/registration.cpp src/ppf.cpp src/template.cpp src/template_cache.cpp
    src/pile.cpp
    src/spin.cpp src/pick_order.cpp
  PUBLIC fruitmesh::core fruitmesh::segment
  PRIVATE TBB::tbb)
