# Tests of the format module (spec/container.md). Golden files live in tests/golden/<version>/;
# format_golden_gen (not built by default) wrote them once: they are read, never regenerated.
overcast_add_gtest(NAME format_container_test SOURCES container_test.cpp
  LIBS overcast::format PkgConfig::XXHASH PkgConfig::ZSTD)
overcast_add_gtest(NAME format_robustness_test SOURCES robustness_test.cpp alloc_tracker.cpp
  LIBS overcast::format PkgConfig::XXHASH PkgConfig::ZSTD)
target_include_directories(format_robustness_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
overcast_add_gtest(NAME format_atomic_write_test SOURCES atomic_write_test.cpp
  LIBS overcast::format PkgConfig::XXHASH)
# The failure-injection hook is a private header of format/.
target_include_directories(format_atomic_write_test PRIVATE ${PROJECT_SOURCE_DIR}/format/src ${PROJECT_SOURCE_DIR}/tests/support)
overcast_add_gtest(NAME format_json_depth_test SOURCES json_depth_test.cpp LIBS overcast::format)
overcast_add_gtest(NAME format_golden_test SOURCES golden_test.cpp
  LIBS overcast::format PkgConfig::XXHASH)
# `overcast inspect` and `overcast validate` end to end: tests/cli/e2e_inspect_validate_test.cpp.

add_executable(format_golden_gen EXCLUDE_FROM_ALL golden_gen.cpp)
target_link_libraries(format_golden_gen PRIVATE overcast::format PkgConfig::XXHASH overcast_test_warnings)
overcast_add_gtest(NAME format_lighting_view_test SOURCES lighting_view_test.cpp LIBS overcast::format)
# The CSV reader of outside input (format/csv.hpp, spec/interchange.md "CSV rules").
overcast_add_gtest(NAME format_csv_test SOURCES csv_test.cpp LIBS overcast::format)
overcast_add_gtest(NAME format_metadata_test SOURCES metadata_test.cpp LIBS overcast::format)
