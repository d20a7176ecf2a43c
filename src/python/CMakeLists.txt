# The Python package: the extension module evorec._evorec (pybind11) and the pure-Python package
# around it (evorec/). The build tree gets a ready package in build/python/evorec (what
# tests/python imports); pip install . (scikit-build-core) installs the module next to the package.
if(NOT EVOREC_HAVE_PYTHON)
  return()
endif()
pybind11_add_module(_evorec MODULE NO_EXTRAS module.cpp convert.cpp run.cpp)
target_link_libraries(_evorec PRIVATE evorec_cli_run)
evorec_target(_evorec)
set(_package_dir ${PROJECT_BINARY_DIR}/python/evorec)
set_target_properties(_evorec PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_package_dir})
file(GLOB _package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/evorec/*)
foreach(_file ${_package_files})
  get_filename_component(_name ${_file} NAME)
  configure_file(${_file} ${_package_dir}/${_name} COPYONLY)
endforeach()
if(SKBUILD)
  install(TARGETS _evorec LIBRARY DESTINATION evorec)
endif()
