# PCL's FPFHEstimation beside fruitmesh's compute_fpfh on the same cloud, normals and radius.
# Standalone (PCL is a peer, never linked into lib/):
#   cmake -S bench/pcl_fpfh -B /tmp/pcl_fpfh -DFRUITMESH_BUILD_DIR=$PWD/build-reg
#   cmake --build /tmp/pcl_fpfh && /tmp/pcl_fpfh/pcl_fpfh
cmake_minimum_required(VERSION 3.18)
project(pcl_fpfh LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(FRUITMESH_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH "fruitmesh sources")
set(FRUITMESH_BUILD_DIR "" CACHE PATH "a fruitmesh build folder holding lib/register and lib/core")
if(NOT FRUITMESH_BUILD_DIR)
  message(FATAL_ERROR "set -DFRUITMESH_BUILD_DIR to a fruitmesh build folder")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search features)
add_executable(pcl_fpfh pcl_fpfh.cpp)
target_include_directories(pcl_fpfh PRIVATE ${PCL_INCLUDE_DIRS}
  ${FRUITMESH_SOURCE_DIR}/lib/core/include ${FRUITMESH_SOURCE_DIR}/lib/register/include)
target_link_libraries(pcl_fpfh PRIVATE
  ${FRUITMESH_BUILD_DIR}/lib/register/libfruitmesh_register.a
  ${FRUITMESH_BUILD_DIR}/lib/segment/libfruitmesh_segment.a
  ${FRUITMESH_BUILD_DIR}/lib/core/libfruitmesh_core.a
  ${PCL_LIBRARIES} Eigen3::Eigen)
