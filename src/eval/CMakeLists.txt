add_library(evorec_eval eval.cpp json_read.cpp bop.cpp bop_metrics.cpp bop_score.cpp target_view.cpp)
target_link_libraries(evorec_eval PUBLIC evorec_core evorec_io evorec_render nlohmann_json::nlohmann_json)
evorec_target(evorec_eval)
