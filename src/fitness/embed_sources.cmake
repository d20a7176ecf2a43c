# Build step: concatenates the OpenCL prelude and kernel sources into a C++ header holding one
# string, so the binary needs no kernel files at run time.
# Usage: cmake -DOUT=<header> -DSOURCES=<a|b|...> -P embed_sources.cmake
string(REPLACE "|" ";" SOURCES "${SOURCES}")
set(_content "")
foreach(_f ${SOURCES})
  file(READ ${_f} _text)
  string(APPEND _content "${_text}\n")
endforeach()
file(WRITE ${OUT}.tmp "// Generated from kernels_cl/ by src/fitness/embed_sources.cmake: do not edit.\n#pragma once\nnamespace evorec::fitness {\ninline const char* const kOpenClSource = R\"evorec_cl(${_content})evorec_cl\";\n}  // namespace evorec::fitness\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
