# The Blender add-on's headless test (run.sh, room_test.py): Blender 3.4 from Debian, the add-on's
# zip and the Python module as built. Not in sanitizer builds: Blender does not load an
# instrumented module (as Python does with the sanitizer runtime preloaded).
if(NOT OVERCAST_SANITIZE)
  add_test(NAME blender.addon
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${PROJECT_BINARY_DIR}/blender/overcast_blender.zip
            ${PROJECT_BINARY_DIR}/python $<TARGET_FILE:overcast> ${CMAKE_CURRENT_BINARY_DIR}/addon)
  set_tests_properties(blender.addon PROPERTIES LABELS "unit;python;blender" TIMEOUT 600)
endif()
