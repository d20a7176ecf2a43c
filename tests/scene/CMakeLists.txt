evorec_test(test_scene SOURCES models_test.cpp target_test.cpp clutter_test.cpp tool_test.cpp
            LIBS evorec_scene evorec_io)
add_dependencies(test_scene evorec-scene)
