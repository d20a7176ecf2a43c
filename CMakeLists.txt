cmake_minimum_required(VERSION 3.22)
project(evorec VERSION 0.1.0 LANGUAGES C CXX)

option(EVOREC_OPENCL "Build the OpenCL fitness backend" ON)
set(EVOREC_CUDA AUTO CACHE STRING "Build the CUDA fitness backend: AUTO, ON or OFF")
set_property(CACHE EVOREC_CUDA PROPERTY STRINGS AUTO ON OFF)
option(EVOREC_PCL "Build the PCL-based parts (FPFH baseline, PCL preprocessing)" ON)
option(EVOREC_TESTS "Build the tests" ON)
set(EVOREC_SKIP_LAYERS "" CACHE STRING "Layers (src/ folders) to leave out, e.g. \"detect;baseline\"")
option(EVOREC_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# Where header-only dependencies (Eigen, nlohmann/json, CLI11) and GoogleTest's sources live on
# machines without Debian's packages (the GPU machine); empty means "use find_package only".
set(EVOREC_THIRD_PARTY_DIR "" CACHE PATH "Fallback folder with eigen3/, nlohmann/, CLI/, nanoflann/, googletest/")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(EvorecTarget)
include(EvorecDependencies)
include(EvorecPython)

add_subdirectory(src)
add_subdirectory(tools)
if(EVOREC_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

message(STATUS "evorec: OpenCL=${EVOREC_HAVE_OPENCL} CUDA=${EVOREC_HAVE_CUDA} PCL=${EVOREC_HAVE_PCL} Python=${EVOREC_HAVE_PYTHON}")
