# Tests of the render module's CPU backend (built with and without Vulkan).
overcast_add_gtest(NAME render_tests SOURCES cpu_raster_test.cpp cone_visibility_test.cpp oriented_box_test.cpp
  LIBS overcast::render)
# The probe residency: streaming into the renderer, against the fully resident render.
overcast_add_gtest(NAME render_residency_tests SOURCES residency_test.cpp LIBS overcast::render)
target_include_directories(render_residency_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# The hybrid against its bake (needs the baker).
overcast_add_gtest(NAME render_bake_tests SOURCES hybrid_bake_test.cpp point_leak_test.cpp
  LIBS overcast::render overcast::baker overcast::scenes)
