# Tests of the baker module. baker_scene_tests cover what needs no codec record encoding
# (loading, saving, sky, tracer); baker_bake_tests the whole bake into container data.
overcast_add_gtest(NAME baker_scene_tests
  SOURCES scene_test.cpp sky_test.cpp tracer_test.cpp
  LIBS overcast::baker OpenEXR::OpenEXR nlohmann_json::nlohmann_json)
target_include_directories(baker_scene_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
overcast_add_gtest(NAME baker_bake_tests
  SOURCES bake_test.cpp estimate_test.cpp lights_test.cpp shard_test.cpp
  LIBS overcast::baker overcast::format OpenEXR::OpenEXR)
target_include_directories(baker_bake_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# End-to-end runs of the `overcast bake` command.
overcast_add_gtest(NAME baker_cli_tests
  SOURCES bake_cli_test.cpp
  LIBS overcast::baker overcast::format nlohmann_json::nlohmann_json)
target_include_directories(baker_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(baker_cli_tests PRIVATE OVERCAST_CLI="$<TARGET_FILE:overcast>")
add_dependencies(baker_cli_tests overcast)
