add_library(evorec_io atomic_file.cpp io_util.cpp lzf.cpp pcd_io.cpp ply_io.cpp xyz_io.cpp
            obj_io.cpp stl_io.cpp cloud_io.cpp sample_mesh.cpp
            model_db.cpp output_plan.cpp json_text.cpp bop_dataset.cpp)
target_link_libraries(evorec_io PUBLIC evorec_core evorec_geometry nlohmann_json::nlohmann_json)
if(EVOREC_HAVE_PNG)
  target_sources(evorec_io PRIVATE png_io.cpp)
  target_link_libraries(evorec_io PRIVATE PNG::PNG)
else()
  target_sources(evorec_io PRIVATE png_io_unavailable.cpp)
endif()
evorec_target(evorec_io)
