# Finds every dependency; each optional one sets EVOREC_HAVE_<NAME>.
find_package(Threads REQUIRED)

find_package(Eigen3 3.3 QUIET NO_MODULE)
if(NOT TARGET Eigen3::Eigen)
  find_path(EIGEN3_INCLUDE_DIR Eigen/Core HINTS ${EVOREC_THIRD_PARTY_DIR}/eigen3 REQUIRED)
  add_library(Eigen3::Eigen INTERFACE IMPORTED)
  target_include_directories(Eigen3::Eigen INTERFACE ${EIGEN3_INCLUDE_DIR})
endif()

find_package(nlohmann_json 3 QUIET)
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_path(NLOHMANN_INCLUDE_DIR nlohmann/json.hpp HINTS ${EVOREC_THIRD_PARTY_DIR} REQUIRED)
  add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED)
  target_include_directories(nlohmann_json::nlohmann_json INTERFACE ${NLOHMANN_INCLUDE_DIR})
endif()

# nanoflann (kd-tree), header-only: Debian's libnanoflann-dev.
find_package(nanoflann QUIET CONFIG)
if(NOT TARGET nanoflann::nanoflann)
  find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp HINTS ${EVOREC_THIRD_PARTY_DIR}/nanoflann REQUIRED)
  add_library(nanoflann::nanoflann INTERFACE IMPORTED)
  target_include_directories(nanoflann::nanoflann INTERFACE ${NANOFLANN_INCLUDE_DIR})
endif()

# libpng (Debian's libpng-dev): BOP depth images and PNG pictures of results. Optional so that a
# machine without its headers (the GPU image) still builds everything else; there reading or
# writing a PNG fails with 69 naming the missing library.
find_package(PNG QUIET)
set(EVOREC_HAVE_PNG ${PNG_FOUND})
if(NOT PNG_FOUND)
  message(WARNING "libpng was not found: BOP datasets and PNG pictures are not available (install libpng-dev)")
endif()

find_package(CLI11 QUIET CONFIG)
if(NOT TARGET CLI11::CLI11)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp HINTS ${EVOREC_THIRD_PARTY_DIR} REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
endif()

set(EVOREC_HAVE_OPENCL OFF)
if(EVOREC_OPENCL)
  find_package(OpenCL)
  if(OpenCL_FOUND)
    set(EVOREC_HAVE_OPENCL ON)
  else()
    message(WARNING "EVOREC_OPENCL is on but no OpenCL SDK was found: apt-get install ocl-icd-opencl-dev opencl-headers")
  endif()
endif()

set(EVOREC_HAVE_CUDA OFF)
if(NOT EVOREC_CUDA STREQUAL "OFF")
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      set(CMAKE_CUDA_ARCHITECTURES 90-real 90-virtual)
    endif()
    enable_language(CUDA)
    find_package(CUDAToolkit REQUIRED)
    set(EVOREC_HAVE_CUDA ON)
  elseif(EVOREC_CUDA STREQUAL "ON")
    message(FATAL_ERROR "EVOREC_CUDA=ON but nvcc was not found")
  endif()
endif()

set(EVOREC_HAVE_PCL OFF)
if(EVOREC_PCL)
  # Debian's VTK config (pulled in by PCL's) needs MPI's C component first; PCL's optional
  # visualization pieces are not used, so their noise is silenced.
  find_package(MPI QUIET COMPONENTS C)
  find_package(PCL 1.10 QUIET COMPONENTS common io kdtree search features filters registration
               sample_consensus segmentation)
  if(PCL_FOUND)
    set(EVOREC_HAVE_PCL ON)
  else()
    message(WARNING "EVOREC_PCL is on but PCL was not found: the FPFH baseline is not built")
  endif()
endif()

if(EVOREC_TESTS)
  find_package(GTest QUIET)
  if(NOT TARGET GTest::gtest_main)
    set(_gtest_src /usr/src/googletest)
    if(EXISTS ${EVOREC_THIRD_PARTY_DIR}/googletest)
      set(_gtest_src ${EVOREC_THIRD_PARTY_DIR}/googletest)
    endif()
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    add_subdirectory(${_gtest_src} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
    add_library(GTest::gtest_main ALIAS gtest_main)
    add_library(GTest::gtest ALIAS gtest)
  endif()
  include(GoogleTest)
endif()

# Random123 (Philox counter-based RNG), header-only: Debian's librandom123-dev.
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h HINTS ${EVOREC_THIRD_PARTY_DIR} REQUIRED)
add_library(Random123::Random123 INTERFACE IMPORTED)
target_include_directories(Random123::Random123 INTERFACE ${RANDOM123_INCLUDE_DIR})

# Bullet (Debian's libbullet-dev) settles `evorec-scene pile`; without it that subcommand is
# left out. CMake's FindBullet module gives absolute include and library paths.
find_package(Bullet QUIET)
set(EVOREC_HAVE_BULLET ${BULLET_FOUND})
if(NOT BULLET_FOUND)
  message(WARNING "Bullet was not found: evorec-scene pile is not built (install libbullet-dev)")
endif()

# FreeType (Debian's libfreetype-dev) draws the labels of `evorec render`'s pictures; without it
# the pictures carry a colour legend only.
find_package(Freetype QUIET)
set(EVOREC_HAVE_FREETYPE ${FREETYPE_FOUND})
if(NOT FREETYPE_FOUND)
  message(WARNING "FreeType was not found: evorec render draws no text labels (install libfreetype-dev)")
endif()
