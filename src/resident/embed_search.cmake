# Build step: concatenates the OpenCL prelude, the shared math headers and kernels_cl/search.cl
# into one C++ string (evorec::resident::kSearchSource), so the binary needs no kernel files.
# Usage: cmake -DOUT=<header> -DSOURCES=<a|b|...> -P embed_search.cmake
string(REPLACE "|" ";" SOURCES "${SOURCES}")
set(_content "")
foreach(_f ${SOURCES})
  file(READ ${_f} _text)
  string(APPEND _content "${_text}\n")
endforeach()
file(WRITE ${OUT}.tmp "// Generated from kernels_cl/ by src/resident/embed_search.cmake: do not edit.\n#pragma once\nnamespace evorec::resident {\ninline const char* const kSearchSource = R\"evorec_search(${_content})evorec_search\";\n}  // namespace evorec::resident\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
