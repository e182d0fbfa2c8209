# A robot of your own flown by ommpc: a damped 3-D pointing device on S² × R³.
# Build against an installed ommpc:
#   cmake -S examples/pendulum -B build-pendulum -DCMAKE_PREFIX_PATH=/usr/local
#   cmake --build build-pendulum && ./build-pendulum/pendulum
cmake_minimum_required(VERSION 3.22)
project(ommpc_pendulum_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(ommpc REQUIRED)

# system.cpp compiles the controller of the system once (OMMPC_INSTANTIATE); loop.cpp, which
# you edit most, links it.
add_executable(pendulum system.cpp loop.cpp)
target_link_libraries(pendulum PRIVATE ommpc::ommpc)
