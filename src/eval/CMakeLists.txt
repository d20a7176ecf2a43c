add_library(evorec_eval eval.cpp json_read.cpp bop.cpp)
target_link_libraries(evorec_eval PUBLIC evorec_core evorec_io nlohmann_json::nlohmann_json)
evorec_target(evorec_eval)
