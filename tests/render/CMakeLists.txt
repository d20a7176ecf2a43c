evorec_test(test_render SOURCES raster_test.cpp picture_test.cpp LIBS evorec_render evorec_geometry)

# The HTML viewer in a real headless browser (Debian's chromium + chromium-driver through
# python3-selenium, which only Debian's /usr/bin/python3 sees); a skip (77) where they are absent.
if(TARGET evorec AND TARGET evorec-scene AND EXISTS /usr/bin/python3)
  add_test(NAME render_viewer_browser
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viewer_browser_test.py
                   $<TARGET_FILE:evorec> $<TARGET_FILE:evorec-scene>)
  set_tests_properties(render_viewer_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
