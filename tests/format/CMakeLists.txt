# Tests of the format module (spec/container.md). Golden files live in tests/golden/<version>/;
# format_golden_gen (not built by default) wrote them once: they are read, never regenerated.
overcast_add_gtest(NAME format_container_test SOURCES container_test.cpp
  LIBS overcast::format PkgConfig::XXHASH PkgConfig::ZSTD)
overcast_add_gtest(NAME format_robustness_test SOURCES robustness_test.cpp alloc_tracker.cpp
  LIBS overcast::format PkgConfig::XXHASH PkgConfig::ZSTD)
overcast_add_gtest(NAME format_atomic_write_test SOURCES atomic_write_test.cpp
  LIBS overcast::format PkgConfig::XXHASH)
# The failure-injection hook is a private header of format/.
target_include_directories(format_atomic_write_test PRIVATE ${PROJECT_SOURCE_DIR}/format/src)
overcast_add_gtest(NAME format_json_depth_test SOURCES json_depth_test.cpp LIBS overcast::format)
overcast_add_gtest(NAME format_golden_test SOURCES golden_test.cpp
  LIBS overcast::format PkgConfig::XXHASH)
overcast_add_gtest(NAME format_cli_test SOURCES cli_inspect_validate_test.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(format_cli_test overcast)

add_executable(format_golden_gen EXCLUDE_FROM_ALL golden_gen.cpp)
target_link_libraries(format_golden_gen PRIVATE overcast::format PkgConfig::XXHASH overcast_test_warnings)
overcast_add_gtest(NAME format_lighting_view_test SOURCES lighting_view_test.cpp LIBS overcast::format)
