cmake_minimum_required(VERSION 3.20)
project(fruitmesh VERSION 0.1.0 LANGUAGES C CXX)

# Release unless the user asked for something else (never forced).
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FRUITMESH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FRUITMESH_BUILD_BENCH "Build the Google Benchmark suites" OFF)
option(FRUITMESH_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(FRUITMESH_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FRUITMESH_CGAL_PUBLIC_ONLY "Use CGAL through its public API only, as on an untested CGAL release" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(FRUITMESH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FRUITMESH_FUZZ needs clang (CXX=clang++ CC=clang)")
  endif()
  # Everything instrumented for coverage and checked by ASan and UBSan; UBSan findings abort
  # so that the fuzzer records them as crashes.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FRUITMESH_SANITIZE AND NOT FRUITMESH_FUZZ)
  # Findings are recoverable so that third-party ones can be suppressed by name
  # (tests/sanitize/ubsan.supp); scripts/sanitize.sh halts on every other one.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(FruitmeshWarnings)
include(FruitmeshModule)

# CONFIG-mode packages first: CGAL's module path would shadow them (docs/architecture.md,
# "Building on Debian 12").
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc ml)  # ml: rf weights, maturity; imgproc: grade
find_package(PNG REQUIRED)   # PNG::PNG, for core's depth and colour images
find_package(ZLIB REQUIRED)  # ZLIB::ZLIB, for core's PNG chunk CRCs
find_package(JPEG REQUIRED)  # JPEG::JPEG, for rig's JPEG textures

add_subdirectory(lib)
add_subdirectory(apps)
include(FruitmeshInstall)

if(FRUITMESH_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()

if(FRUITMESH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(FRUITMESH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The Python module (python/, docs/python.md): FRUITMESH_PYTHON, on when pybind11 and Python 3's
# headers are found.
include(python/FruitmeshPython.cmake)
if(FRUITMESH_PYTHON)
  add_subdirectory(python)
endif()
