cmake_minimum_required(VERSION 3.25)
project(rubble VERSION 0.1.0 LANGUAGES CXX)

option(RUBBLE_ENABLE_OPENMP "Thread the force and integration loops with OpenMP" ON)
option(RUBBLE_ENABLE_MPI "Domain decomposition with MPI (on when MPI is found; OFF for a serial build)" ON)
option(RUBBLE_ENABLE_CUDA "CUDA backend (reserved, not implemented yet)" OFF)
option(RUBBLE_ENABLE_PYTHON "pybind11 module (reserved, not implemented yet)" OFF)
option(RUBBLE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RUBBLE_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)

foreach(opt CUDA PYTHON)
  if(RUBBLE_ENABLE_${opt})
    message(FATAL_ERROR "RUBBLE_ENABLE_${opt} is reserved for a later release and cannot be enabled yet")
  endif()
endforeach()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Floating point: a * b + c is never fused into one FMA. Results then do not depend on the
# instruction set (nor on which contacts share a SIMD register in the force loop), and stay
# bitwise the same on any machine and any number of threads.
add_compile_options(-ffp-contract=off)
option(RUBBLE_NATIVE "Compile for the build machine's instruction set (-march=native): the force loop's SIMD tiles then use its widest vectors; OFF for a binary that runs on any x86-64" ON)
if(RUBBLE_NATIVE)
  add_compile_options(-march=native)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # the force loop's SIMD tiles are compiled also for AVX2 and AVX-512, chosen at start-up
  add_compile_definitions(RUBBLE_TILE_TARGET_CLONES=1)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.74 REQUIRED) # Boost.Math: incomplete beta, erf (header-only)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED) # libtinyobjloader-dev: OBJ mesh import
find_package(NLopt CONFIG REQUIRED) # libnlopt-dev: the optimisers of `rubble calibrate`
if(RUBBLE_ENABLE_OPENMP)
  find_package(OpenMP REQUIRED)
endif()
# MPI (libopenmpi-dev): ON by default, and used when found. When it is not found the build
# goes on without it (a warning, not an error): the cache keeps ON, so installing MPI and
# configuring again turns it on; a normal variable shadows the option for this configuration.
# The C++ bindings (deprecated since MPI 2.2) are skipped; rubble uses the C API.
if(RUBBLE_ENABLE_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(WARNING "RUBBLE_ENABLE_MPI is ON but no MPI was found (install libopenmpi-dev "
      "openmpi-bin): building without MPI")
    set(RUBBLE_ENABLE_MPI OFF)
  endif()
endif()
message(STATUS "rubble: MPI ${RUBBLE_ENABLE_MPI}")

add_subdirectory(src)
add_subdirectory(apps/rubble)
if(RUBBLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RUBBLE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
