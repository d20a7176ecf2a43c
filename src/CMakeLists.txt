# One folder per layer; a layer is added once it has its CMakeLists.txt.
# Dependency order: core -> device, geometry -> io, render (geometry) -> fitness, optim -> resident -> search -> recognize, scene, eval -> baseline, detect -> cli -> python
foreach(layer core device geometry io render fitness optim resident search recognize scene eval baseline detect cli python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt AND NOT layer IN_LIST EVOREC_SKIP_LAYERS)
    add_subdirectory(${layer})
  endif()
endforeach()
