find_package(GTest REQUIRED)

# One test program per file tests/<area>/test_<name>.cpp, named <area>_<name>.
#
# Under OMMPC_SANITIZE (scripts/test.sh --sanitize, the second half of CI) every program is built
# and run under AddressSanitizer + UBSan. With OMMPC_LAYERS=core the control/ and sim/ suites
# (which need those layers) are not built.
# Test programs are compiled at -O1 whatever the build type (the library, the command line and
# the benchmarks keep -O3): they check correctness, not speed, and -O1 roughly halves their
# compile time on a 2-core machine. A precompiled header (GoogleTest, Eigen) is shared by all.
add_library(ommpc_test_pch OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/pch.cpp)
target_link_libraries(ommpc_test_pch PRIVATE ommpc::ommpc GTest::gtest ommpc_build_flags)
target_compile_options(ommpc_test_pch PRIVATE -O1)
target_precompile_headers(ommpc_test_pch PRIVATE <gtest/gtest.h> <Eigen/Core> <Eigen/Dense>
                          <string> <vector> <cmath>)
file(GLOB_RECURSE OMMPC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src IN LISTS OMMPC_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(area ${dir} NAME)
  string(REPLACE "test_" "" name ${name})
  if(OMMPC_LAYERS STREQUAL "core" AND (area MATCHES "^(control|sim|config|io|cli)$" OR name STREQUAL "system_suite"))
    continue()
  endif()
  set(target test_${area}_${name})
  add_executable(${target} ${src})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE -O1)
  target_precompile_headers(${target} REUSE_FROM ommpc_test_pch)
  target_link_libraries(${target} PRIVATE ommpc::ommpc GTest::gtest GTest::gtest_main
                        nlohmann_json::nlohmann_json ommpc_build_flags)
  if(area STREQUAL "io" AND TARGET ommpc_hdf5)  # the HDF5 log (src/hdf5/)
    target_link_libraries(${target} PRIVATE ommpc_hdf5)
  endif()
  if(area STREQUAL "qp")  # the benchmark QP families and the dense reference (benchcases/)
    target_link_libraries(${target} PRIVATE ommpc_benchcases)
  endif()
  add_test(NAME ${area}.${name} COMMAND ${target})
endforeach()

# Install the built library into a temporary prefix and build a consumer project against it.
if(NOT OMMPC_SANITIZE)
  add_test(NAME package.find_package_consumer
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_check
                   -DCXX=${CMAKE_CXX_COMPILER}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_check.cmake)
endif()

# Compile-fail tests: each tests/compile_fail/*.cpp holds a mistake a user makes when writing a
# system or a manifold, and a first line `// EXPECT: <regex>` naming the message the library must
# give; the test passes only when the compiler's output matches it (good_system.cpp, the
# positive control, expects no output at all).
get_target_property(OMMPC_EIGEN_INCLUDE Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
file(GLOB OMMPC_COMPILE_FAIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/*.cpp)
foreach(src IN LISTS OMMPC_COMPILE_FAIL_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  file(STRINGS ${src} expect LIMIT_COUNT 1 REGEX "^// EXPECT: ")
  string(REGEX REPLACE "^// EXPECT: " "" expect "${expect}")
  add_test(NAME compile_fail.${name}
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -Wall -Wextra -Wpedantic
                   -I${PROJECT_SOURCE_DIR}/include "-I$<JOIN:${OMMPC_EIGEN_INCLUDE},;-I>" ${src}
           COMMAND_EXPAND_LISTS)
  if(expect STREQUAL "^$")
    # The positive control: compiles, prints nothing.
    set_tests_properties(compile_fail.${name} PROPERTIES FAIL_REGULAR_EXPRESSION ".")
  else()
    set_tests_properties(compile_fail.${name} PROPERTIES PASS_REGULAR_EXPRESSION "${expect}")
  endif()
endforeach()
