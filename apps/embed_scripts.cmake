# Writes plot_scripts.hpp: each apps/plots/*.py as a C++ raw string (so the binary is
# self-contained and `--plot` works from any directory).
# plot_common.py (the helpers every script uses) is not embedded on its own: its text replaces
# the line that imports it in each script, so each written script stands alone.
file(GLOB scripts ${SRC_DIR}/*.py)
file(READ ${SRC_DIR}/plot_common.py common)
# the line `from plot_common import <names>  # noqa: E402  (inlined by apps/embed_scripts.cmake)`
set(import_regex "from plot_common import [A-Za-z_, ]+  # noqa: E402  \\(inlined by apps/embed_scripts\\.cmake\\)")
set(out "// Generated from apps/plots/*.py by apps/embed_scripts.cmake; do not edit.\n#pragma once\n")
foreach(s IN LISTS scripts)
  get_filename_component(n ${s} NAME_WE)
  if(n STREQUAL "plot_common")
    continue()
  endif()
  string(REPLACE "_" ";" parts ${n})
  set(cname "")
  foreach(p IN LISTS parts)
    string(SUBSTRING ${p} 0 1 first)
    string(TOUPPER ${first} first)
    string(SUBSTRING ${p} 1 -1 rest)
    string(APPEND cname "${first}${rest}")
  endforeach()
  file(READ ${s} body)
  string(REGEX MATCH "${import_regex}" import_line "${body}")
  if(import_line STREQUAL "")
    message(FATAL_ERROR "${s}: the line 'from plot_common import ...  # noqa: E402  (inlined by "
                        "apps/embed_scripts.cmake)' is missing")
  endif()
  string(REPLACE "${import_line}" "${common}" body "${body}")
  string(APPEND out "inline constexpr const char* k${cname}Py = R\"PYSCRIPT(${body})PYSCRIPT\";\n")
endforeach()
file(WRITE ${OUT_FILE}.tmp "${out}")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT_FILE}.tmp ${OUT_FILE})
