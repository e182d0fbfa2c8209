find_package(benchmark REQUIRED)

# One benchmark program per file bench/bench_<name>.cpp.
file(GLOB OMMPC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS OMMPC_BENCH_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ommpc::ommpc benchmark::benchmark benchmark::benchmark_main
                                        $<TARGET_NAME_IF_EXISTS:ommpc_benchcases>
                                        $<TARGET_NAME_IF_EXISTS:ommpc_hdf5> ommpc_build_flags)
endforeach()

# A short smoke run of the manifold benchmarks as part of the tests (not a measurement).
if(OMMPC_BUILD_TESTS AND TARGET bench_manifold)
  add_test(NAME bench.manifold_smoke COMMAND bench_manifold --benchmark_min_time=0.001)
endif()
