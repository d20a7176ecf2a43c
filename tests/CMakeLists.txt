# Tests mirror src/: tests/<layer>/ tests src/<layer>/.
# evorec_test(NAME SOURCES... LIBS ...) builds one GoogleTest binary and registers its tests.
# EVOREC_UNITY_TESTS compiles each test binary's C++ sources as one translation unit: gtest,
# Eigen and the std headers are parsed, and their templates instantiated, once per binary (a clean
# build is faster; an edit recompiles the whole binary, so it is off for day-to-day builds).
# tools/ci_sanitize.sh turns it on: names at namespace scope (anonymous namespaces included)
# must then be unique among the sources of one test binary.
option(EVOREC_UNITY_TESTS "Compile each test binary as one unity translation unit" OFF)
# Options appended to the test binaries' compile lines (after the build type's flags, so "-O1"
# wins over -O2): CI's sanitizer build compiles the test code, not the code under test, at -O1.
set(EVOREC_TEST_COMPILE_OPTIONS "" CACHE STRING "Extra compile options of the test binaries")
function(evorec_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  if(EVOREC_UNITY_TESTS)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  target_compile_options(${name} PRIVATE ${EVOREC_TEST_COMPILE_OPTIONS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    EVOREC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EVOREC_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    EVOREC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  evorec_target(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(layer core geometry io render fitness optim resident search recognize scene eval baseline detect cli python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt AND NOT layer IN_LIST EVOREC_SKIP_LAYERS)
    add_subdirectory(${layer})
  endif()
endforeach()

# libFuzzer targets (clang only): tools/ci_fuzz.sh configures a build with EVOREC_FUZZ=ON.
option(EVOREC_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)
if(EVOREC_FUZZ)
  add_subdirectory(fuzz)
endif()
