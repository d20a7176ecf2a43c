add_library(evorec_scene mesh_builder.cpp models.cpp sampling.cpp sensor.cpp degrade.cpp
            scene_common.cpp target.cpp clutter.cpp load.cpp)
target_link_libraries(evorec_scene PUBLIC evorec_core evorec_io nlohmann_json::nlohmann_json)
evorec_target(evorec_scene)
