find_package(GTest REQUIRED)

# One test program per file tests/<area>/test_<name>.cpp, named <area>_<name>.
file(GLOB_RECURSE OMMPC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src IN LISTS OMMPC_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(area ${dir} NAME)
  string(REPLACE "test_" "" name ${name})
  set(target test_${area}_${name})
  add_executable(${target} ${src})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ommpc::ommpc GTest::gtest GTest::gtest_main ommpc_build_flags)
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
