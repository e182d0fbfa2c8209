# libFuzzer targets, one per parser/loader (fuzz/README.md). Configured only with
# -DOMMPC_FUZZ=ON and clang (scripts/fuzz.sh does both, in build-fuzz/). The library sources a
# loader runs through (config/, reference/, surfaces/, models/, manifold/ and the sim
# configuration readers) are compiled again here with the targets' instrumentation: coverage for
# the fuzzer, AddressSanitizer and UndefinedBehaviorSanitizer including float-cast-overflow,
# nothing recoverable. The rest of the library, which the YAML targets link but no loader runs
# (solvers, controllers, the closed loops), is compiled plainly at -O0: the fuzz build then takes
# minutes, not an hour, on two cores. The `ommpc` target itself is not built.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OMMPC_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(OMMPC_FUZZ_SANITIZE -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                        -fno-omit-frame-pointer -gline-tables-only)
find_package(CLI11 CONFIG REQUIRED)
if(OMMPC_SANITIZE)
  # Inside the sanitizer build (scripts/test.sh --sanitize, CI): the targets replay their corpora
  # against the library of that build, already under ASan + UBSan + float-cast-overflow; only the
  # targets' own files get libFuzzer's driver. No second library build.
  set(OMMPC_FUZZ_PARSER_LIB ommpc::ommpc)
  set(OMMPC_FUZZ_YAML_LIBS ommpc::ommpc)
else()
  set(OMMPC_FUZZ_SANITIZE -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                          -fno-omit-frame-pointer -gline-tables-only)
  # The file formats need only these layers: a small instrumented library of them builds in a few
  # minutes, so those targets need not wait for the whole library (which the YAML targets need,
  # through the sim configuration loaders).
  file(GLOB OMMPC_FUZZ_PARSER_SOURCES ${PROJECT_SOURCE_DIR}/src/config/*.cpp
       ${PROJECT_SOURCE_DIR}/src/util/*.cpp ${PROJECT_SOURCE_DIR}/src/reference/*.cpp
       ${PROJECT_SOURCE_DIR}/src/surfaces/*.cpp ${PROJECT_SOURCE_DIR}/src/models/*.cpp
       ${PROJECT_SOURCE_DIR}/src/manifold/*.cpp)
  # The controllers compiled once for the models (models/instances_*.cpp) run in no loader.
  file(GLOB OMMPC_FUZZ_INSTANCES ${PROJECT_SOURCE_DIR}/src/models/instances_*.cpp)
  list(REMOVE_ITEM OMMPC_FUZZ_PARSER_SOURCES ${OMMPC_FUZZ_INSTANCES})
  add_library(ommpc_fuzz_parsers STATIC ${OMMPC_FUZZ_PARSER_SOURCES})
  target_include_directories(ommpc_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(ommpc_fuzz_parsers PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
  target_compile_options(ommpc_fuzz_parsers PRIVATE -fsanitize=fuzzer-no-link ${OMMPC_FUZZ_SANITIZE})

  file(GLOB OMMPC_FUZZ_SIM_READERS ${PROJECT_SOURCE_DIR}/src/sim/*_params.cpp
       ${PROJECT_SOURCE_DIR}/src/sim/*_scenario.cpp)
  add_library(ommpc_fuzz_sim_readers STATIC ${OMMPC_FUZZ_SIM_READERS})
  target_link_libraries(ommpc_fuzz_sim_readers PUBLIC ommpc_fuzz_parsers)
  target_compile_options(ommpc_fuzz_sim_readers PRIVATE -fsanitize=fuzzer-no-link
                                                        ${OMMPC_FUZZ_SANITIZE})
  file(GLOB OMMPC_FUZZ_REST ${PROJECT_SOURCE_DIR}/src/control/*.cpp ${PROJECT_SOURCE_DIR}/src/qp/*.cpp
       ${PROJECT_SOURCE_DIR}/src/sim/*.cpp ${PROJECT_SOURCE_DIR}/src/io/*.cpp ${OMMPC_FUZZ_INSTANCES})
  list(REMOVE_ITEM OMMPC_FUZZ_REST ${OMMPC_FUZZ_SIM_READERS})
  add_library(ommpc_fuzz_rest STATIC ${OMMPC_FUZZ_REST})
  target_link_libraries(ommpc_fuzz_rest PUBLIC ommpc_fuzz_parsers)
  target_compile_options(ommpc_fuzz_rest PRIVATE -O0)

  set(OMMPC_FUZZ_PARSER_LIB ommpc_fuzz_parsers)
  # Twice: the two libraries refer to each other.
  set(OMMPC_FUZZ_YAML_LIBS ommpc_fuzz_sim_readers ommpc_fuzz_rest ommpc_fuzz_sim_readers
                           ommpc_fuzz_rest)
endif()

set(OMMPC_FUZZ_TARGETS trajectory_csv waypoint_csv path_csv quadrotor_yaml ugv_yaml pgm grid_csv
                       ply xyz cli)
foreach(t IN LISTS OMMPC_FUZZ_TARGETS)
  add_executable(fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cpp)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${OMMPC_FUZZ_SANITIZE} -Wall -Wextra)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${OMMPC_FUZZ_SANITIZE})
  if(t MATCHES "_yaml$")
    target_link_libraries(fuzz_${t} PRIVATE ${OMMPC_FUZZ_YAML_LIBS})
  elseif(t STREQUAL "cli")
    # the command line's parser (apps/cli.cpp) and its value checks (apps/output.cpp)
    target_sources(fuzz_cli PRIVATE ${PROJECT_SOURCE_DIR}/apps/cli.cpp
                                    ${PROJECT_SOURCE_DIR}/apps/output.cpp)
    target_include_directories(fuzz_cli PRIVATE ${PROJECT_SOURCE_DIR}/apps)
    target_link_libraries(fuzz_cli PRIVATE ommpc::ommpc CLI11::CLI11 nlohmann_json::nlohmann_json)
  else()
    target_link_libraries(fuzz_${t} PRIVATE ${OMMPC_FUZZ_PARSER_LIB})
  endif()
  # Replay (cheap, for CI): every file of the seed corpus and of the regressions, once each.
  add_test(NAME fuzz.replay.${t}
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --replay-one $<TARGET_FILE:fuzz_${t}> ${t})
  set_tests_properties(fuzz.replay.${t} PROPERTIES ENVIRONMENT OMMPC_FUZZ_BUILD=${CMAKE_BINARY_DIR})
endforeach()
