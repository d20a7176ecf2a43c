add_library(evorec_io atomic_file.cpp io_util.cpp lzf.cpp pcd_io.cpp ply_io.cpp xyz_io.cpp
            obj_io.cpp stl_io.cpp cloud_io.cpp sample_mesh.cpp
            model_db.cpp output_plan.cpp json_text.cpp png_io.cpp bop_dataset.cpp)
target_link_libraries(evorec_io PUBLIC evorec_core evorec_geometry nlohmann_json::nlohmann_json
                      PRIVATE PNG::PNG)
evorec_target(evorec_io)
