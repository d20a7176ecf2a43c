# The Python package (src/python): built when pybind11 and Python's headers are found
# (EVOREC_PYTHON=AUTO), required with ON, skipped with OFF and in sanitizer builds (an ASan
# module cannot be loaded into an uninstrumented python). pip install . (scikit-build-core,
# pyproject.toml) configures this same tree with EVOREC_PYTHON=ON and the venv's interpreter.
set(EVOREC_PYTHON AUTO CACHE STRING "Build the Python package: AUTO, ON or OFF")
set_property(CACHE EVOREC_PYTHON PROPERTY STRINGS AUTO ON OFF)
set(EVOREC_HAVE_PYTHON OFF)
if(EVOREC_PYTHON STREQUAL "OFF" OR (EVOREC_SANITIZE AND NOT EVOREC_PYTHON STREQUAL "ON"))
  return()
endif()
# Debian's interpreter, whose numpy and pytest the tests use, before whatever python3 is first
# on PATH (a pyenv or conda one); pip's build passes its own.
if(NOT DEFINED Python3_EXECUTABLE AND NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
if(DEFINED Python_EXECUTABLE AND NOT DEFINED Python3_EXECUTABLE)
  set(Python3_EXECUTABLE ${Python_EXECUTABLE})
endif()
if(EVOREC_PYTHON STREQUAL "ON")
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
else()
  find_package(Python3 QUIET COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(EVOREC_HAVE_PYTHON ON)
endif()
