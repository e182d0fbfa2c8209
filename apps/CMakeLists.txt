find_package(CLI11 CONFIG REQUIRED)
file(GLOB OMMPC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ommpc_cli ${OMMPC_APP_SOURCES})
set_target_properties(ommpc_cli PROPERTIES OUTPUT_NAME ommpc RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(ommpc_cli PRIVATE ommpc::ommpc CLI11::CLI11 ommpc_build_flags
                                        $<TARGET_NAME_IF_EXISTS:ommpc_benchcases>)
install(TARGETS ommpc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(OMMPC_BUILD_TESTS)
  add_test(NAME cli.check COMMAND ommpc_cli check --samples 200)
  set_tests_properties(cli.check PROPERTIES PASS_REGULAR_EXPRESSION "all checks passed")
  add_test(NAME cli.bench_json COMMAND ommpc_cli bench --json --qps 20 --steps 50)
  set_tests_properties(cli.bench_json PROPERTIES PASS_REGULAR_EXPRESSION
    "\"case\": \"qp-family/N=8/cold\".*\"case\": \"qp-family/N=40/warm\".*\"case\": \"quadrotor-step/N=20\".*\"case\": \"ugv-size-step/N=45\", \"median_us\": [0-9.]+, \"p99_us\": [0-9.]+, \"max_us\": [0-9.]+, \"iters_mean\": [0-9.]+}")
  add_test(NAME cli.bad_option COMMAND ommpc_cli bench --qps -3)
  set_tests_properties(cli.bad_option PROPERTIES WILL_FAIL TRUE)
endif()
