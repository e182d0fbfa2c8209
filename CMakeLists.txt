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

set(OMMPC_LAYERS all CACHE STRING
    "Library layers: all, or core (without control/ and sim/, which need all of core)")
set_property(CACHE OMMPC_LAYERS PROPERTY STRINGS all core)
file(GLOB_RECURSE OMMPC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
if(OMMPC_LAYERS STREQUAL "core")
  list(FILTER OMMPC_SOURCES EXCLUDE REGEX "/src/(control|sim)/")
  if(OMMPC_BUILD_APPS OR OMMPC_BUILD_BENCH)
    message(FATAL_ERROR "OMMPC_LAYERS=core: the command line and the benchmarks need all layers")
  endif()
elseif(NOT OMMPC_LAYERS STREQUAL "all")
  message(FATAL_ERROR "OMMPC_LAYERS must be all or core, got '${OMMPC_LAYERS}'")
endif()
add_library(ommpc ${OMMPC_SOURCES})
add_library(ommpc::ommpc ALIAS ommpc)
target_include_directories(ommpc PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(ommpc PUBLIC cxx_std_20)
# yaml-cpp and nlohmann-json (header-only, used by src/config, src/sim) stay private: no public
# header includes them.
target_link_libraries(ommpc PUBLIC Eigen3::Eigen PRIVATE yaml-cpp
                      $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
                      $<BUILD_INTERFACE:ommpc_build_flags>)
set_target_properties(ommpc PROPERTIES POSITION_INDEPENDENT_CODE ON)

include(cmake/install.cmake)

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
