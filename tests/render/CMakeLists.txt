# Tests of the render module: the CPU backend, the shading model's steps, the scene checks and
# image I/O, built with and without Vulkan; the Vulkan backend's in vulkan/ (with Vulkan only).
overcast_add_gtest(NAME render_tests
  SOURCES cpu_raster_test.cpp cone_visibility_test.cpp oriented_box_test.cpp shading_model_test.cpp
          scene_checks_test.cpp image_io_test.cpp
  LIBS overcast::render)
# cone_visibility_test holds render's internal cone tracer (render/src/frame.hpp) to closed forms.
target_include_directories(render_tests PRIVATE ${PROJECT_SOURCE_DIR}/render/src)
# The backend factory, with and without Vulkan.
overcast_add_gtest(NAME render_backends_tests SOURCES backends_test.cpp LIBS overcast::backends)
target_compile_definitions(render_backends_tests PRIVATE OVERCAST_TEST_HAVE_VULKAN=$<BOOL:${OVERCAST_VULKAN}>)
# The probe residency: streaming into the renderer, against the fully resident render.
overcast_add_gtest(NAME render_residency_tests SOURCES residency_test.cpp LIBS overcast::render)
target_include_directories(render_residency_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# The hybrid against its bake (needs the baker).
overcast_add_gtest(NAME render_bake_tests SOURCES hybrid_bake_test.cpp point_leak_test.cpp
  LIBS overcast::render overcast::baker overcast::scenes)

if(OVERCAST_VULKAN)
  add_subdirectory(vulkan)
endif()
