# The Python package `ommpc` (docs/python.md): the compiled extension `_ommpc` and the pure-Python
# modules next to it, laid out in <build>/python/ommpc/ so that
#   PYTHONPATH=<build>/python python3 -c "import ommpc"
# works straight from the build tree; `cmake --install <build> --component python` copies the same
# package into the interpreter's site directory (OMMPC_PYTHON_INSTALL_DIR).
set(OMMPC_PY_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/ommpc)

# One translation unit per area (the bindings compile in parallel, each in modest memory).
pybind11_add_module(_ommpc MODULE NO_EXTRAS  # no LTO: a faster link, and no LTO-only false warnings
  src/module.cpp
  src/manifold.cpp
  src/models.cpp
  src/mpc_quadrotor.cpp
  src/mpc_ground_vehicle.cpp
  src/reference.cpp
  src/robots.cpp
  src/sim.cpp
  src/sim_robots.cpp
  src/testing.cpp)
target_link_libraries(_ommpc PRIVATE ommpc::ommpc ommpc_build_flags)
target_include_directories(_ommpc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(_ommpc PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${OMMPC_PY_PACKAGE_DIR}
                                        CXX_VISIBILITY_PRESET hidden)

# The pure-Python files, copied at configure time (an edit re-runs the configuration).
file(GLOB OMMPC_PY_FILES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/ommpc
     ${CMAKE_CURRENT_SOURCE_DIR}/ommpc/*.py ${CMAKE_CURRENT_SOURCE_DIR}/ommpc/*.pyi
     ${CMAKE_CURRENT_SOURCE_DIR}/ommpc/py.typed)
set(OMMPC_PY_FILES_ABS "")
foreach(f IN LISTS OMMPC_PY_FILES)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/ommpc/${f} ${OMMPC_PY_PACKAGE_DIR}/${f} COPYONLY)
  list(APPEND OMMPC_PY_FILES_ABS ${CMAKE_CURRENT_SOURCE_DIR}/ommpc/${f})
endforeach()

# Installation: the site directory of OMMPC_PYTHON under the prefix, relative to it so that
# `cmake --install --prefix P` relocates it (Debian, prefix /usr/local:
# lib/python3.X/dist-packages, which Debian's python3 has on sys.path).
if(NOT DEFINED OMMPC_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${OMMPC_PYTHON} -c
            "import sysconfig; print(sysconfig.get_path('platlib', vars={'base': '/PREFIX', 'platbase': '/PREFIX'}))"
    OUTPUT_VARIABLE OMMPC_PY_SITE OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT OMMPC_PY_SITE MATCHES "^/PREFIX/")
    message(FATAL_ERROR "could not ask ${OMMPC_PYTHON} for its site directory (${OMMPC_PY_SITE})")
  endif()
  # Debian's default scheme (posix_local) puts /usr/local/ under the base itself
  string(REGEX REPLACE "^/PREFIX/(local/)?" "" OMMPC_PY_SITE "${OMMPC_PY_SITE}")
  set(OMMPC_PYTHON_INSTALL_DIR ${OMMPC_PY_SITE} CACHE STRING
      "Where `cmake --install` puts the ommpc Python package (relative: under the prefix)")
endif()
install(TARGETS _ommpc LIBRARY DESTINATION ${OMMPC_PYTHON_INSTALL_DIR}/ommpc COMPONENT python)
install(FILES ${OMMPC_PY_FILES_ABS} DESTINATION ${OMMPC_PYTHON_INSTALL_DIR}/ommpc COMPONENT python)

if(OMMPC_BUILD_TESTS)
  # no __pycache__ in the source tree
  set(OMMPC_PY_TEST_ENV "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "PYTHONDONTWRITEBYTECODE=1")
  if(TARGET ommpc_cli)
    list(APPEND OMMPC_PY_TEST_ENV "OMMPC_CLI=$<TARGET_FILE:ommpc_cli>")
  endif()
  add_test(NAME python.pytest
           COMMAND ${OMMPC_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # RUN_SERIAL: the threads-beat-serial tests need both cores to themselves
  set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${OMMPC_PY_TEST_ENV}" TIMEOUT 300
                                                RUN_SERIAL TRUE)
endif()
