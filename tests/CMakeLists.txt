# Tests mirror src/: tests/<layer>/ tests src/<layer>/.
# evorec_test(NAME SOURCES... LIBS ...) builds one GoogleTest binary and registers its tests.
function(evorec_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    EVOREC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EVOREC_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    EVOREC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  evorec_target(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(layer core geometry io fitness optim resident search recognize scene eval baseline detect cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt AND NOT layer IN_LIST EVOREC_SKIP_LAYERS)
    add_subdirectory(${layer})
  endif()
endforeach()

# libFuzzer targets (clang only): tools/ci_fuzz.sh configures a build with EVOREC_FUZZ=ON.
option(EVOREC_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)
if(EVOREC_FUZZ)
  add_subdirectory(fuzz)
endif()
