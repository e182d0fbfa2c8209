# Installs the already built ommpc of BUILD_DIR into a temporary prefix (`cmake --install`, as a
# packager would) and builds and runs the consumer project against it.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGV}\n${out}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/consumer -B ${WORK_DIR}/consumer -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer)
run(${WORK_DIR}/consumer/consumer)
message(STATUS "consumer built against the installed package and ran")

# ommpc::core alone where yaml-cpp cannot be found, -march=native, AddressSanitizer.
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/consumer_core -B ${WORK_DIR}/consumer_core
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_DISABLE_FIND_PACKAGE_yaml-cpp=TRUE)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer_core)
run(${WORK_DIR}/consumer_core/consumer_core)
message(STATUS "ommpc::core consumer (no yaml-cpp, -march=native, ASan) built and ran")

# The worked example of docs/adding-a-robot.md, as a user builds it.
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/pendulum -B ${WORK_DIR}/pendulum
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/pendulum)
run(${WORK_DIR}/pendulum/pendulum)
message(STATUS "examples/pendulum built against the installed package and tracked")
