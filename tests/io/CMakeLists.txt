evorec_test(test_io SOURCES round_trip_test.cpp real_data_test.cpp bad_input_test.cpp
            mesh_normals_test.cpp model_db_test.cpp atomic_file_test.cpp far_origin_test.cpp
            output_plan_test.cpp bounded_input_test.cpp reader_edges_test.cpp LIBS evorec_io)
# PNG round trips and BOP datasets (PNG depth images) need libpng.
if(EVOREC_HAVE_PNG)
  target_sources(test_io PRIVATE png_io_test.cpp bop_dataset_test.cpp)
  target_link_libraries(test_io PRIVATE PNG::PNG)
endif()
# The fault counter is per process: its own binary, so EVOREC_FAULT touches nothing else.
evorec_test(test_io_fault SOURCES fault_test.cpp LIBS evorec_io)
# cmd_info.cpp is compiled here too, so `evorec info` is tested without the whole CLI.
evorec_test(test_io_info SOURCES info_command_test.cpp ${PROJECT_SOURCE_DIR}/src/cli/cmd_info.cpp
            LIBS evorec_io CLI11::CLI11)
