# Benchmark cases shared by bench/ (Google Benchmark) and the `ommpc bench` command.
file(GLOB OMMPC_BENCHCASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(OMMPC_BENCHCASE_SOURCES)
  add_library(ommpc_benchcases STATIC ${OMMPC_BENCHCASE_SOURCES})
  target_include_directories(ommpc_benchcases PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(ommpc_benchcases PUBLIC ommpc::ommpc PRIVATE ommpc_build_flags)
endif()
