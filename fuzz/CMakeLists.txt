# libFuzzer targets, one per parser/loader (fuzz/README.md). Configured only with
# -DOMMPC_FUZZ=ON and clang (scripts/fuzz.sh does both, in build-fuzz/). The library is compiled
# with the same instrumentation (coverage for the fuzzer, AddressSanitizer,
# UndefinedBehaviorSanitizer including float-cast-overflow, nothing recoverable).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OMMPC_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(OMMPC_FUZZ_SANITIZE -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                        -fno-omit-frame-pointer -g)
target_compile_options(ommpc PRIVATE -fsanitize=fuzzer-no-link ${OMMPC_FUZZ_SANITIZE})
target_link_options(ommpc INTERFACE -fsanitize=address,undefined,float-cast-overflow)

set(OMMPC_FUZZ_TARGETS trajectory_csv waypoint_csv path_csv quadrotor_yaml ugv_yaml pgm grid_csv
                       ply xyz)
foreach(t IN LISTS OMMPC_FUZZ_TARGETS)
  add_executable(fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cpp)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${OMMPC_FUZZ_SANITIZE} -Wall -Wextra)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${OMMPC_FUZZ_SANITIZE})
  target_link_libraries(fuzz_${t} PRIVATE ommpc::ommpc)
  # Replay (cheap, for CI): every file of the seed corpus and of the regressions, once each.
  add_test(NAME fuzz.replay.${t}
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --replay-one $<TARGET_FILE:fuzz_${t}> ${t})
endforeach()
