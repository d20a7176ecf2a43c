evorec_test(test_scene SOURCES models_test.cpp target_test.cpp ray_cut_test.cpp clutter_test.cpp tool_test.cpp
            load_test.cpp
            LIBS evorec_scene evorec_io)
add_dependencies(test_scene evorec-scene)
if(EVOREC_HAVE_BULLET)
  evorec_test(test_pile SOURCES pile_test.cpp scanner_test.cpp physics_test.cpp pile_tool_test.cpp LIBS evorec_scene evorec_io)
  add_dependencies(test_pile evorec-scene)
endif()
