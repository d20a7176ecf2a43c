# Build step: concatenates OpenCL preludes, shared headers and kernels into a C++ header holding
# one string, so binaries need no kernel files at run time.
# Usage: cmake -DOUT=<header> -DSOURCES=<a|b|...> -DNAME=<namespace::variable> -P EmbedSources.cmake
string(REPLACE "|" ";" SOURCES "${SOURCES}")
string(REGEX REPLACE "::[^:]+$" "" _namespace "${NAME}")
string(REGEX REPLACE "^.*::" "" _variable "${NAME}")
set(_content "")
foreach(_f ${SOURCES})
  file(READ ${_f} _text)
  string(APPEND _content "${_text}\n")
endforeach()
file(WRITE ${OUT}.tmp "// Generated from kernels_cl/ by cmake/EmbedSources.cmake: do not edit.\n#pragma once\nnamespace ${_namespace} {\ninline const char* const ${_variable} = R\"evorec_cl(${_content})evorec_cl\";\n}  // namespace ${_namespace}\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
