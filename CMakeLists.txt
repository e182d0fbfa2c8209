cmake_minimum_required(VERSION 3.22)
project(ommpc VERSION 0.1.0 DESCRIPTION "On-manifold model predictive control" LANGUAGES CXX)

option(OMMPC_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(OMMPC_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(OMMPC_BUILD_APPS "Build the ommpc command line" ${PROJECT_IS_TOP_LEVEL})
option(OMMPC_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OMMPC_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
option(OMMPC_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Warnings and sanitizers for the project's own targets; not exported to consumers.
add_library(ommpc_build_flags INTERFACE)
target_compile_options(ommpc_build_flags INTERFACE -Wall -Wextra -Wpedantic)
if(OMMPC_NATIVE)
  target_compile_options(ommpc_build_flags INTERFACE -march=native)
endif()
if(OMMPC_SANITIZE)
  set(OMMPC_SANITIZERS address,undefined)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    string(APPEND OMMPC_SANITIZERS ",float-cast-overflow")  # float -> int casts out of range
  endif()
  target_compile_options(ommpc_build_flags INTERFACE -fsanitize=${OMMPC_SANITIZERS}
                                                     -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(ommpc_build_flags INTERFACE -fsanitize=${OMMPC_SANITIZERS})
endif()

# Three libraries, each layer depending only on those below it (README, "Layout"):
#   ommpc::core  Eigen only: manifolds, systems, models, references, surfaces, qp, mpc
#   ommpc::io    configuration files (yaml-cpp, private) and file helpers
#   ommpc::sim   plants, closed loops, baselines, comparison (nlohmann-json, private)
#   ommpc::ommpc all of them
# OMMPC_LAYERS=core builds ommpc::core alone (and its tests).
set(OMMPC_LAYERS all CACHE STRING "Library layers: all, or core (ommpc::core alone)")
set_property(CACHE OMMPC_LAYERS PROPERTY STRINGS all core)
if(NOT OMMPC_LAYERS MATCHES "^(all|core)$")
  message(FATAL_ERROR "OMMPC_LAYERS must be all or core, got '${OMMPC_LAYERS}'")
endif()
if(OMMPC_LAYERS STREQUAL "core" AND (OMMPC_BUILD_APPS OR OMMPC_BUILD_BENCH))
  message(FATAL_ERROR "OMMPC_LAYERS=core: the command line and the benchmarks need all layers")
endif()
function(ommpc_layer_sources out)
  set(files "")
  foreach(dir IN LISTS ARGN)
    file(GLOB_RECURSE f CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${dir}/*.cpp)
    list(APPEND files ${f})
  endforeach()
  set(${out} ${files} PARENT_SCOPE)
endfunction()
function(ommpc_layer name)
  add_library(ommpc_${name} ${ARGN})
  add_library(ommpc::${name} ALIAS ommpc_${name})
  set_target_properties(ommpc_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(ommpc_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(ommpc_${name} PUBLIC cxx_std_20)
  target_link_libraries(ommpc_${name} PRIVATE $<BUILD_INTERFACE:ommpc_build_flags>)
endfunction()

ommpc_layer_sources(OMMPC_CORE_SOURCES manifold models qp reference surfaces mpc util)
ommpc_layer(core ${OMMPC_CORE_SOURCES})
# Eigen's static alignment is part of the ABI (the layout of every fixed-size member): 16 bytes
# by default, 32 or 64 with -march=native on an AVX / AVX-512 machine. Fixing it for the library
# and every consumer makes a consumer compiled with other flags agree with the installed library
# (tested: tests/consumer with -march=native under AddressSanitizer). Eigen then uses unaligned
# loads for the wider packets.
target_compile_definitions(ommpc_core PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=16)
target_link_libraries(ommpc_core PUBLIC Eigen3::Eigen)
set(OMMPC_EXPORTED_TARGETS ommpc_core)
if(OMMPC_LAYERS STREQUAL "all")
  ommpc_layer_sources(OMMPC_IO_SOURCES config io)
  ommpc_layer(io ${OMMPC_IO_SOURCES})
  target_link_libraries(ommpc_io PUBLIC ommpc_core PRIVATE yaml-cpp)
  ommpc_layer_sources(OMMPC_SIM_SOURCES control sim)
  ommpc_layer(sim ${OMMPC_SIM_SOURCES})
  # nlohmann-json is header-only and used in src/sim only: no public header includes it.
  target_link_libraries(ommpc_sim PUBLIC ommpc_core ommpc_io
                        PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
  add_library(ommpc INTERFACE)
  add_library(ommpc::ommpc ALIAS ommpc)
  set_target_properties(ommpc PROPERTIES EXPORT_NAME ommpc)
  target_link_libraries(ommpc INTERFACE ommpc_core ommpc_io ommpc_sim)
  list(APPEND OMMPC_EXPORTED_TARGETS ommpc_io ommpc_sim ommpc)
else()
  add_library(ommpc INTERFACE)
  add_library(ommpc::ommpc ALIAS ommpc)
  target_link_libraries(ommpc INTERFACE ommpc_core)
endif()

include(cmake/install.cmake)

# The HDF5 log (src/hdf5/, `ommpc sim ... --hdf5`, docs/logs.md): built when CMake finds the HDF5 C
# library (Debian's libhdf5-dev, installed by scripts/setup.sh); internal to the command line,
# its tests and benchmarks (the installed library does not depend on HDF5).
if(OMMPC_LAYERS STREQUAL "all" AND (OMMPC_BUILD_BENCH OR OMMPC_BUILD_APPS OR OMMPC_BUILD_TESTS))
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(OMMPC_HDF5 QUIET IMPORTED_TARGET hdf5)
  endif()
  if(OMMPC_HDF5_FOUND)
    add_library(ommpc_hdf5 STATIC ${PROJECT_SOURCE_DIR}/src/hdf5/hdf5_log.cpp)
    set_target_properties(ommpc_hdf5 PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_include_directories(ommpc_hdf5 PUBLIC ${PROJECT_SOURCE_DIR}/src/hdf5)
    target_compile_definitions(ommpc_hdf5 PUBLIC OMMPC_HAVE_HDF5=1)
    target_link_libraries(ommpc_hdf5 PUBLIC ommpc_io PkgConfig::OMMPC_HDF5 PRIVATE ommpc_build_flags)
  else()
    message(STATUS "HDF5 not found: no --hdf5 logs (install libhdf5-dev)")
  endif()
endif()

if(OMMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OMMPC_BUILD_BENCH OR OMMPC_BUILD_APPS OR OMMPC_BUILD_TESTS)
  add_subdirectory(benchcases)
endif()
if(OMMPC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(OMMPC_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(OMMPC_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

# Python bindings: the `ommpc` package (python/, docs/python.md). On by default when this is the
# top-level project and Debian's pybind11-dev is installed; off under the sanitizers (a sanitized
# extension cannot be loaded into an unsanitized interpreter) and with OMMPC_LAYERS=core.
set(OMMPC_PYTHON "/usr/bin/python3" CACHE FILEPATH
    "The Python interpreter the bindings are built for (Debian's, which has NumPy)")
if(NOT EXISTS "${OMMPC_PYTHON}")
  find_program(OMMPC_PYTHON_FOUND NAMES python3)
  set(OMMPC_PYTHON "${OMMPC_PYTHON_FOUND}" CACHE FILEPATH "" FORCE)
endif()
set(Python_EXECUTABLE "${OMMPC_PYTHON}")
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
set(OMMPC_PYTHON_DEFAULT OFF)
if(PROJECT_IS_TOP_LEVEL AND pybind11_FOUND AND NOT OMMPC_SANITIZE AND OMMPC_LAYERS STREQUAL "all")
  set(OMMPC_PYTHON_DEFAULT ON)
endif()
option(OMMPC_BUILD_PYTHON "Build the Python bindings (pybind11)" ${OMMPC_PYTHON_DEFAULT})
if(OMMPC_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "OMMPC_BUILD_PYTHON=ON needs pybind11 (Debian: pybind11-dev)")
  endif()
  if(OMMPC_SANITIZE)
    message(FATAL_ERROR "OMMPC_BUILD_PYTHON=ON and OMMPC_SANITIZE=ON: a sanitized extension "
                        "cannot be loaded into an unsanitized python")
  endif()
  if(NOT OMMPC_LAYERS STREQUAL "all")
    message(FATAL_ERROR "OMMPC_BUILD_PYTHON=ON needs OMMPC_LAYERS=all")
  endif()
  add_subdirectory(python)
endif()
