find_package(CLI11 CONFIG REQUIRED)
file(GLOB OMMPC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB OMMPC_PLOT_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plots/*.py)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/plot_scripts.hpp
  COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR}/plots
          -DOUT_FILE=${CMAKE_CURRENT_BINARY_DIR}/plot_scripts.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_scripts.cmake
  DEPENDS ${OMMPC_PLOT_SCRIPTS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_scripts.cmake
  COMMENT "Embedding plot scripts")
# The commit and build type for `ommpc --version`: regenerated at every build, rewritten only
# when they change (apps/build_info.cmake).
set(OMMPC_BUILD_INFO ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
add_custom_target(ommpc_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${PROJECT_SOURCE_DIR} -DOUT_FILE=${OMMPC_BUILD_INFO}
          -DBUILD_TYPE=$<CONFIG> -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${OMMPC_BUILD_INFO}
  VERBATIM)
add_executable(ommpc_cli ${OMMPC_APP_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/plot_scripts.hpp
                         ${OMMPC_BUILD_INFO})
add_dependencies(ommpc_cli ommpc_build_info)
target_include_directories(ommpc_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(ommpc_cli PROPERTIES OUTPUT_NAME ommpc RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(ommpc_cli PRIVATE ommpc::ommpc CLI11::CLI11 nlohmann_json::nlohmann_json ommpc_build_flags
                                        $<TARGET_NAME_IF_EXISTS:ommpc_benchcases>
                                        $<TARGET_NAME_IF_EXISTS:ommpc_hdf5>)
install(TARGETS ommpc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The 3-D replay page (--replay, docs/replay.md): web/src/replay.js and three.js bundled by
# web/build.mjs (node + esbuild from web/node_modules, installed by scripts/setup.sh; nothing is
# downloaded here) into replay.bundle.js in the build directory, embedded into the binary as
# string literals (embed_replay.cmake). Without node or web/node_modules the binary is built
# without it and --replay says to run scripts/setup.sh.
set(OMMPC_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
find_program(OMMPC_NODE NAMES node nodejs)
set(OMMPC_REPLAY_BUNDLE "")
if(OMMPC_NODE AND EXISTS "${OMMPC_NODE}" AND EXISTS ${OMMPC_WEB_DIR}/node_modules/three/package.json
   AND EXISTS ${OMMPC_WEB_DIR}/node_modules/esbuild/package.json)
  set(OMMPC_REPLAY_BUNDLE ${CMAKE_CURRENT_BINARY_DIR}/replay.bundle.js)
  file(GLOB OMMPC_WEB_SOURCES CONFIGURE_DEPENDS ${OMMPC_WEB_DIR}/src/*.js)
  set(web_stamp "")
  if(EXISTS ${OMMPC_WEB_DIR}/node_modules/.package-lock.json)  # rewritten by npm ci
    set(web_stamp ${OMMPC_WEB_DIR}/node_modules/.package-lock.json)
  endif()
  add_custom_command(
    OUTPUT ${OMMPC_REPLAY_BUNDLE}
    COMMAND ${OMMPC_NODE} ${OMMPC_WEB_DIR}/build.mjs ${OMMPC_REPLAY_BUNDLE}
    WORKING_DIRECTORY ${OMMPC_WEB_DIR}
    DEPENDS ${OMMPC_WEB_SOURCES} ${OMMPC_WEB_DIR}/build.mjs ${OMMPC_WEB_DIR}/package-lock.json
            ${web_stamp}
    COMMENT "Bundling the 3-D replay viewer (web/, three.js)")
else()
  message(STATUS "ommpc: no node or no web/node_modules: the command line is built without the "
                 "3-D replay viewer (--replay); run scripts/setup.sh, then cmake again")
endif()
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/replay_bundle.cpp
  COMMAND ${CMAKE_COMMAND} "-DBUNDLE=${OMMPC_REPLAY_BUNDLE}"
          -DOUT_FILE=${CMAKE_CURRENT_BINARY_DIR}/replay_bundle.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_replay.cmake
  DEPENDS ${OMMPC_REPLAY_BUNDLE} ${CMAKE_CURRENT_SOURCE_DIR}/embed_replay.cmake
  COMMENT "Embedding the 3-D replay viewer")
file(GLOB OMMPC_REPLAY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/replay/*.cpp)
add_library(ommpc_replay STATIC ${OMMPC_REPLAY_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/replay_bundle.cpp)
target_include_directories(ommpc_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ommpc_replay PUBLIC ommpc::ommpc PRIVATE nlohmann_json::nlohmann_json
                                                              ommpc_build_flags)
target_link_libraries(ommpc_cli PRIVATE ommpc_replay)
if(OMMPC_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_executable(test_replay_writer ${PROJECT_SOURCE_DIR}/tests/replay/replay_writer.cpp)
  target_link_libraries(test_replay_writer PRIVATE ommpc_replay GTest::gtest GTest::gtest_main
                        nlohmann_json::nlohmann_json ommpc_build_flags)
  add_test(NAME replay.writer COMMAND test_replay_writer)
  # The page in a real browser (headless Chromium): frames and poses against the CSV log, a
  # screenshot that is not blank. Skips (77) only when no browser is installed.
  add_test(NAME replay.browser
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/replay/replay_browser.py
                   $<TARGET_FILE:ommpc_cli> ${CMAKE_BINARY_DIR}/replay_browser)
  set_tests_properties(replay.browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()

if(OMMPC_BUILD_TESTS)
  add_test(NAME cli.check COMMAND ommpc_cli check --samples 200)
  set_tests_properties(cli.check PROPERTIES PASS_REGULAR_EXPRESSION "all checks passed")
  add_test(NAME cli.bench_json COMMAND ommpc_cli bench --json --qps 20 --steps 50)
  set_tests_properties(cli.bench_json PROPERTIES PASS_REGULAR_EXPRESSION
    "\"case\": \"qp-family/N=8/cold\".*\"case\": \"qp-family/N=40/warm\".*\"case\": \"quadrotor-step/N=20\".*\"case\": \"quadrotor-step/N=40\".*\"case\": \"ugv-size-step/N=45\",[ \n]+\"median_us\": [0-9.]+,[ \n]+\"p99_us\": [0-9.]+,[ \n]+\"max_us\": [0-9.]+,[ \n]+\"iters_mean\": [0-9.]+,[ \n]+\"failures\": 0")
  add_test(NAME cli.bad_option COMMAND ommpc_cli bench --qps -3)
  set_tests_properties(cli.bad_option PROPERTIES WILL_FAIL TRUE)
  # The conventions of the command line (docs/cli.md): usage on a bare ommpc (exit 2), help,
  # did you mean, --version, defaults and examples in every --help, usage errors exit 2, the
  # completion scripts sourced by bash (and zsh when installed), the tables in 100 columns.
  add_test(NAME cli.conventions COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/conventions.sh
                                        $<TARGET_FILE:ommpc_cli>)
  set_tests_properties(cli.conventions PROPERTIES PASS_REGULAR_EXPRESSION "all CLI convention checks passed"
                                                  FAIL_REGULAR_EXPRESSION "FAIL:" TIMEOUT 900)
endif()

if(OMMPC_BUILD_TESTS)
  set(cli_data ${PROJECT_SOURCE_DIR}/tests/cli)
  add_test(NAME cli.sim_quadrotor_json
           COMMAND ommpc_cli sim quadrotor -t hover,polynomial --plant ideal --json -q)
  set_tests_properties(cli.sim_quadrotor_json PROPERTIES PASS_REGULAR_EXPRESSION
    "\"trajectory\": \"hover\".*\"pos_err_mean_m\": [0-9.e-]+,[ \n]+\"pos_err_rms_m\": [0-9.e-]+,[ \n]+\"pos_err_max_m\": .*\"att_err_mean_deg\": .*\"roll_turn_deg\": .*\"max_thrust_g\": .*\"step_us_p99\": .*\"solver_failures\": 0.*\"wall_time_s\": .*\"trajectory\": \"polynomial\"")
  add_test(NAME cli.sim_bad_key COMMAND ommpc_cli sim quadrotor -t hover -c ${cli_data}/bad_key.yaml)
  set_tests_properties(cli.sim_bad_key PROPERTIES PASS_REGULAR_EXPRESSION
    "bad_key.yaml:3: unknown key 'mpc.horizn'")
  add_test(NAME cli.sim_bad_type COMMAND ommpc_cli sim quadrotor -t hover -c ${cli_data}/bad_type.yaml)
  set_tests_properties(cli.sim_bad_type PROPERTIES PASS_REGULAR_EXPRESSION
    "bad_type.yaml:4: mpc.dt")
  add_test(NAME cli.sim_unknown_trajectory COMMAND ommpc_cli sim quadrotor -t loop-the-loop)
  set_tests_properties(cli.sim_unknown_trajectory PROPERTIES PASS_REGULAR_EXPRESSION
    "unknown trajectory 'loop-the-loop'.*helix-flips")
  add_test(NAME cli.sim_plot
           COMMAND ommpc_cli sim quadrotor -t hover -q --plot --out ${CMAKE_BINARY_DIR}/cli_sim_plot)
  set_tests_properties(cli.sim_plot PROPERTIES PASS_REGULAR_EXPRESSION "figures written to")
  # The recovery study: its keys and the exit code (the recovery itself is asserted in
  # tests/sim/test_recovery.cpp and tests/mpc/test_sqp.cpp).
  add_test(NAME cli.sim_recovery_json
           COMMAND ommpc_cli sim quadrotor --scenario recovery --trials 3
                   --controllers ommpc-sqp,geometric --json -q)
  set_tests_properties(cli.sim_recovery_json PROPERTIES PASS_REGULAR_EXPRESSION
    "\"controller\": \"ommpc-sqp\",[ \n]+\"trials\": 3,.*\"inverted\": 1,.*\"altitude_lost_max_m\": [0-9.e-]+,.*\"controller\": \"geometric\"")
  add_test(NAME cli.sim_recovery_plot
           COMMAND ommpc_cli sim quadrotor --scenario recovery --trials 2 --controllers ommpc-sqp,ommpc
                   -q --plot --out ${CMAKE_BINARY_DIR}/cli_recovery_plot)
  set_tests_properties(cli.sim_recovery_plot PROPERTIES PASS_REGULAR_EXPRESSION "figures written to")
  add_test(NAME cli.sim_recovery_bad_controller
           COMMAND ommpc_cli sim quadrotor --scenario recovery --controllers pid)
  set_tests_properties(cli.sim_recovery_bad_controller PROPERTIES PASS_REGULAR_EXPRESSION
    "unknown controller 'pid'.*ommpc-reference")
  # --keys: every key of sim, mpc (constraints too) and plant with default and range, exit 0
  add_test(NAME cli.sim_quadrotor_keys COMMAND ommpc_cli sim quadrotor --keys)
  set_tests_properties(cli.sim_quadrotor_keys PROPERTIES PASS_REGULAR_EXPRESSION
    "sim\\.plant +realistic +ideal \\| realistic.*mpc\\.horizon +20 +\\[1, 400\\].*mpc\\.drag +auto +auto \\| 3 x .*mpc\\.q_inner +\\[1\\.0, 1\\.0, 1\\.0, 1\\.0\\] +4 x .*mpc\\.constraints\\.tilt_max +0\\.0 +\\[0\\.0, 89\\.9\\].*plant\\.motor\\.tau_up +0\\.015 .*plant\\.envelope\\.max_rate +200\\.0")
  add_test(NAME cli.sim_quadrotor_keys_config
           COMMAND ommpc_cli sim quadrotor --keys -c ${PROJECT_SOURCE_DIR}/config/paper.yaml)
  set_tests_properties(cli.sim_quadrotor_keys_config PROPERTIES PASS_REGULAR_EXPRESSION
    "mpc\\.horizon +8 +\\[1, 400\\]")
  add_test(NAME cli.sim_no_trajectory COMMAND ommpc_cli sim quadrotor)
  set_tests_properties(cli.sim_no_trajectory PROPERTIES PASS_REGULAR_EXPRESSION
    "give -t/--trajectory")
endif()

if(OMMPC_BUILD_TESTS)
  add_test(NAME cli.sim_ugv_json COMMAND ommpc_cli sim ugv -s hills -p figure-eight --plant ideal --json -q)
  set_tests_properties(cli.sim_ugv_json PROPERTIES PASS_REGULAR_EXPRESSION
    "\"path\": \"figure-eight\".*\"pos_err_mean_m\": .*\"yaw_err_mean_deg\": .*\"speed_err_mean_mps\": .*\"solver_failures\": 0")
  add_test(NAME cli.sim_ugv_keys COMMAND ommpc_cli sim ugv --keys)
  set_tests_properties(cli.sim_ugv_keys PROPERTIES PASS_REGULAR_EXPRESSION
    "sim\\.speed +2\\.4 +\\[0\\.01, 30\\.0\\].*mpc\\.r +\\[0\\.5, 0\\.5\\] +2 x .*surface\\.pgm_origin +\\[-40\\.0, -40\\.0\\].*plant\\.kinematics +model +model \\| exact.*plant\\.localization\\.heading_bias +0\\.01")
  add_test(NAME cli.sim_ugv_outside COMMAND ommpc_cli sim ugv -s saddle -p road-loop -q)
  set_tests_properties(cli.sim_ugv_outside PROPERTIES PASS_REGULAR_EXPRESSION "domain")
  add_test(NAME cli.sim_ugv_plot COMMAND ommpc_cli sim ugv -s road -p s-curve --plant ideal -q --plot
                                         --out ${CMAKE_BINARY_DIR}/cli_ugv_plot)
  set_tests_properties(cli.sim_ugv_plot PROPERTIES PASS_REGULAR_EXPRESSION "figures written to")
  # The pendulum through the generic loop: within 1 deg, no failure, both poles (the values'
  # bounds are asserted in tests/sim/test_pendulum.cpp; here the command's keys and exit code).
  add_test(NAME cli.sim_pendulum_json COMMAND ommpc_cli sim pendulum --start-angle 179 --json -q)
  set_tests_properties(cli.sim_pendulum_json PROPERTIES PASS_REGULAR_EXPRESSION
    "\"robot\": \"pendulum\".*\"solver_failures\": 0,.*\"diverged\": false.*\"time_to_1deg_s\": 0\\.[0-9]+")
  add_test(NAME cli.sim_pendulum_plot COMMAND ommpc_cli sim pendulum --plant realistic -q --plot
                                             --out ${CMAKE_BINARY_DIR}/cli_pendulum_plot)
  set_tests_properties(cli.sim_pendulum_plot PROPERTIES PASS_REGULAR_EXPRESSION "figures written to")
  add_test(NAME cli.sim_pendulum_keys COMMAND ommpc_cli sim pendulum --keys)
  set_tests_properties(cli.sim_pendulum_keys PROPERTIES PASS_REGULAR_EXPRESSION
    "mpc\\.horizon +30 +\\[1, 2000\\].*mpc\\.accel_max +40\\.0 +\\[0\\.001, 1\\.0e\\+06\\]")
  add_test(NAME cli.sim_pendulum_bad_config COMMAND ommpc_cli sim pendulum
                                                    -c ${PROJECT_SOURCE_DIR}/tests/cli/pendulum_bad.yaml)
  set_tests_properties(cli.sim_pendulum_bad_config PROPERTIES PASS_REGULAR_EXPRESSION
    "pendulum_bad\\.yaml:3: mpc\\.horizon = 0 is out of range")
  # The slung load: both controllers, their keys and exit code (the bounds on the values are
  # asserted in tests/sim/test_slung_load.cpp).
  add_test(NAME cli.sim_slung_load_json COMMAND ommpc_cli sim slung-load -t transfer --json -q)
  set_tests_properties(cli.sim_slung_load_json PROPERTIES PASS_REGULAR_EXPRESSION
    "\"robot\": \"slung-load\".*\"controller\": \"ommpc\".*\"residual_swing_deg\".*\"controller\": \"ommpc-unaware\"")
  add_test(NAME cli.sim_slung_load_plot COMMAND ommpc_cli sim slung-load --plant realistic -q --plot
                                               --out ${CMAKE_BINARY_DIR}/cli_slung_load_plot)
  set_tests_properties(cli.sim_slung_load_plot PROPERTIES PASS_REGULAR_EXPRESSION "figures written to")
  add_test(NAME cli.sim_slung_load_bad_config COMMAND ommpc_cli sim slung-load
                                                      -c ${PROJECT_SOURCE_DIR}/tests/cli/slung_load_bad.yaml)
  set_tests_properties(cli.sim_slung_load_bad_config PROPERTIES PASS_REGULAR_EXPRESSION
    "slung_load_bad\\.yaml:4: unknown key 'model\\.cable_lenght'.*did you mean 'cable_length'")
  add_test(NAME cli.sim_slung_load_twice COMMAND ommpc_cli sim slung-load --controllers ommpc,ommpc)
  set_tests_properties(cli.sim_slung_load_twice PROPERTIES PASS_REGULAR_EXPRESSION
    "--controllers: 'ommpc' is given twice")
  add_test(NAME cli.sim_slung_load_bad_controller COMMAND ommpc_cli sim slung-load --controllers pid)
  set_tests_properties(cli.sim_slung_load_bad_controller PROPERTIES PASS_REGULAR_EXPRESSION
    "--controllers: 'pid' is not one of ommpc, ommpc-unaware")
endif()

if(OMMPC_BUILD_TESTS)
  add_test(NAME cli.compare_json
           COMMAND ommpc_cli compare -t hover,polynomial --controllers ommpc,geometric --json -q
                   --no-figures --out ${CMAKE_BINARY_DIR}/cli_compare)
  set_tests_properties(cli.compare_json PROPERTIES PASS_REGULAR_EXPRESSION
    "\"controller\": \"ommpc\",[ \n]+\"trajectory\": \"hover\",[ \n]+\"pos_err_mean_m\": [0-9.e-]+,.*\"att_err_mean_deg\": .*\"failed\": false,[ \n]+\"step_us_median\": .*\"controller\": \"geometric\",[ \n]+\"trajectory\": \"polynomial\"")
  add_test(NAME cli.compare_report
           COMMAND ommpc_cli compare -t vertical-circle-flips --controllers ommpc,euler-mpc -q
                   --out ${CMAKE_BINARY_DIR}/cli_compare_report)
  set_tests_properties(cli.compare_report PROPERTIES PASS_REGULAR_EXPRESSION "report written to .*report.html")
  add_test(NAME cli.hostile COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/hostile.sh
                                     $<TARGET_FILE:ommpc_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.hostile PROPERTIES PASS_REGULAR_EXPRESSION "all hostile-input checks passed"
                                              FAIL_REGULAR_EXPRESSION "FAIL:")
  add_test(NAME cli.compare_time_scale
           COMMAND ommpc_cli compare -t polynomial --time-scale 1.0,2.0 --controllers ommpc,geometric
                   -q --no-figures --out ${CMAKE_BINARY_DIR}/cli_compare_limits)
  set_tests_properties(cli.compare_time_scale PROPERTIES PASS_REGULAR_EXPRESSION
    "polynomial@2 .*## Actuator limits.*\\| polynomial \\| 1\\.00 \\|.*\\| polynomial \\| 2\\.00 \\|.*\\| polynomial \\| ommpc \\| [0-9.]+ / [0-9.]+")
  add_test(NAME cli.compare_time_scale_twice COMMAND ommpc_cli compare --time-scale 1.2,1.2)
  set_tests_properties(cli.compare_time_scale_twice PROPERTIES PASS_REGULAR_EXPRESSION
    "--time-scale: 1.2.* given twice")
  add_test(NAME cli.compare_bad_controller COMMAND ommpc_cli compare --controllers pid)
  set_tests_properties(cli.compare_bad_controller PROPERTIES PASS_REGULAR_EXPRESSION
    "unknown controller 'pid'")
endif()
