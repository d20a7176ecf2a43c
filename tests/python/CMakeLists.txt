# The Python package's tests (pytest) against the build tree's package (build/python) and CLI.
# CI runs them again against the package `pip install .` put into a virtual environment.
if(NOT EVOREC_HAVE_PYTHON)
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                RESULT_VARIABLE _no_pytest OUTPUT_QUIET ERROR_QUIET)
if(_no_pytest)
  message(STATUS "evorec: ${Python3_EXECUTABLE} has no pytest or numpy: tests/python not registered")
  return()
endif()
add_test(NAME python_package
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_package PROPERTIES TIMEOUT 600 ENVIRONMENT
  "PYTHONPATH=${PROJECT_BINARY_DIR}/python;EVOREC_BUILD_DIR=${PROJECT_BINARY_DIR}")
