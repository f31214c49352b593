fruitmesh_add_module(complete SOURCES src/mirror.cpp src/revolution.cpp PUBLIC fruitmesh::frame)
