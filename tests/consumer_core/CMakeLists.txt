# A consumer of ommpc::core alone, on a machine view where yaml-cpp is not found
# (run_consumer_check.cmake configures it with CMAKE_DISABLE_FIND_PACKAGE_yaml-cpp), compiled
# with -march=native (Eigen's static alignment 32 or 64 bytes there, 16 in the library's
# default build) under AddressSanitizer: the exported EIGEN_MAX_STATIC_ALIGN_BYTES must make
# both sides agree on every object's layout.
cmake_minimum_required(VERSION 3.22)
project(ommpc_consumer_core LANGUAGES CXX)
find_package(ommpc CONFIG REQUIRED COMPONENTS core)
if(TARGET ommpc::io)
  message(FATAL_ERROR "ommpc::io was loaded although yaml-cpp is not to be found")
endif()
add_executable(consumer_core main.cpp)
target_compile_options(consumer_core PRIVATE -march=native -fsanitize=address -fno-omit-frame-pointer)
target_link_options(consumer_core PRIVATE -fsanitize=address)
target_link_libraries(consumer_core PRIVATE ommpc::core)
