# Tests of the runtime module. The streaming and World tests also carry the label "tsan"
# (OVERCAST_TSAN=1 tools/test.sh runs them under ThreadSanitizer).
overcast_add_gtest(NAME runtime_streaming_tests SOURCES streaming_test.cpp
  LIBS overcast::runtime LABELS unit tsan)
overcast_add_gtest(NAME runtime_index_tests SOURCES probe_index_test.cpp LIBS overcast::runtime)
overcast_add_gtest(NAME runtime_atlas_tests SOURCES atlas_test.cpp surroundings_test.cpp occlusion_model_test.cpp LIBS overcast::runtime)
overcast_add_gtest(NAME runtime_shading_tests SOURCES shading_test.cpp LIBS overcast::runtime)
# The World's loads run on the pool's worker and hand their cells over to the engine thread:
# also under ThreadSanitizer.
overcast_add_gtest(NAME runtime_world_tests SOURCES world_test.cpp LIBS overcast::runtime LABELS unit tsan)
target_include_directories(runtime_world_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# `overcast sample` end to end: tests/cli/e2e_sample_test.cpp.
# Occlusion on a box baked by overcast::baker.
overcast_add_gtest(NAME runtime_baked_tests SOURCES baked_box_test.cpp LIBS overcast::runtime overcast::baker)
target_include_directories(runtime_baked_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/baker)  # quick_bake
# Soak of the streaming pool: 20 000 adversarial moves in the default suite and under TSan,
# 1 000 000 with label long.
overcast_add_gtest(NAME runtime_soak_tests SOURCES streaming_soak_test.cpp LIBS overcast::runtime LABELS unit tsan)
overcast_add_gtest(NAME runtime_soak_long_tests SOURCES streaming_soak_test.cpp LIBS overcast::runtime LABELS long)
target_compile_definitions(runtime_soak_long_tests PRIVATE OVERCAST_SOAK_MOVES=1000000)
# World::open of a 100x-area level (scenes::tiled_level) maps it without reading it whole.
overcast_add_gtest(NAME runtime_scale_tests SOURCES world_scale_test.cpp LIBS overcast::runtime overcast::scenes)
