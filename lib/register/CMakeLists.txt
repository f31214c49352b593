fruitmesh_add_module(register
  SOURCES src/features.cpp src/registration.cpp src/ppf.cpp src/pile.cpp src/spin.cpp
  PUBLIC fruitmesh::core fruitmesh::segment)
