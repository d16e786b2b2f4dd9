# Tests of the baker module. baker_scene_tests cover what needs no codec record encoding
# (loading, saving, sky, tracer); baker_bake_tests the whole bake into container data.
overcast_add_gtest(NAME baker_scene_tests
  SOURCES scene_test.cpp sky_test.cpp tracer_test.cpp gltf_ext_test.cpp gltf_accessor_test.cpp
  LIBS TinyGLTF::TinyGLTF overcast::baker OpenEXR::OpenEXR nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer PkgConfig::STB)
target_include_directories(baker_scene_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)
overcast_add_gtest(NAME baker_bake_tests
  SOURCES bake_test.cpp bounce_cache_test.cpp estimate_test.cpp lights_test.cpp shard_test.cpp
  LIBS overcast::baker overcast::format OpenEXR::OpenEXR)
target_include_directories(baker_bake_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)
# End-to-end runs of the `overcast bake` command: tests/cli/e2e_bake_test.cpp.
