# evorec-bench: throughput tables, one source file per table (bench_<name>.cpp), registered in main.cpp.
add_executable(evorec-bench main.cpp)
target_link_libraries(evorec-bench PRIVATE evorec_fitness evorec_geometry CLI11::CLI11)
evorec_target(evorec-bench)
# Under the sanitizers only the detect table is built: bench_detect_quick (tests/detect) is the
# only run of evorec-bench there, and the other tables are throughput numbers ASan would distort.
set(_bench_all ON)
if(EVOREC_SANITIZE)
  set(_bench_all OFF)
endif()
if(_bench_all)
  target_sources(evorec-bench PRIVATE bench_fitness.cpp bench_nearest.cpp)
  target_compile_definitions(evorec-bench PRIVATE EVOREC_BENCH_KERNELS=1)
endif()
# The device-loop tables, when the resident layer is built.
if(_bench_all AND TARGET evorec_resident)
  target_sources(evorec-bench PRIVATE bench_resident.cpp bench_resident_batch.cpp)
  target_link_libraries(evorec-bench PRIVATE evorec_resident evorec_search)
  target_compile_definitions(evorec-bench PRIVATE EVOREC_BENCH_RESIDENT=1)
  if(EVOREC_HAVE_CUDA)  # the card's ceilings, measured beside the device loop
    target_sources(evorec-bench PRIVATE cuda_ceilings.cpp ceilings.cu)
    target_include_directories(evorec-bench PRIVATE ${PROJECT_SOURCE_DIR}/kernels_cuda ${PROJECT_SOURCE_DIR}/kernels_cl)
    target_link_libraries(evorec-bench PRIVATE evorec_device CUDA::cudart)
    set_source_files_properties(ceilings.cu PROPERTIES COMPILE_OPTIONS "-lineinfo")
  endif()
endif()
# The recognition-latency table, when the recognizer and the scene generator are built.
if(_bench_all AND TARGET evorec_recognize AND TARGET evorec_scene)
  target_sources(evorec-bench PRIVATE bench_recognize.cpp bench_recognize_cpu.cpp)
  target_link_libraries(evorec-bench PRIVATE evorec_recognize evorec_scene evorec_io)
  target_compile_definitions(evorec-bench PRIVATE EVOREC_BENCH_RECOGNIZE=1)
endif()
# The detection table (time and peak memory vs models, points, instances), when the detector is built.
if(TARGET evorec_detect AND TARGET evorec_scene AND EXISTS ${PROJECT_SOURCE_DIR}/src/detect/detector.cpp)
  target_sources(evorec-bench PRIVATE bench_detect.cpp bench_detect_scene.cpp)
  target_link_libraries(evorec-bench PRIVATE evorec_detect evorec_scene evorec_io nlohmann_json::nlohmann_json)
  target_include_directories(evorec-bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/detect)  # clutter_fixture.h
  target_compile_definitions(evorec-bench PRIVATE EVOREC_BENCH_DETECT=1)
endif()
