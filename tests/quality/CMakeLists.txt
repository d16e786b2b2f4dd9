# The lighting quality suite (label quality): generated scenes baked, rendered and compared with
# the path-traced reference through the overcast binary. Also labelled vulkan: the binary loads
# Mesa's driver, whose leaks at unload LeakSanitizer cannot be told about (tools/test.sh).
overcast_add_gtest(NAME quality_tests
  SOURCES quality_test.cpp ${PROJECT_SOURCE_DIR}/tests/cli/e2e_support.cpp
  LIBS overcast::codec overcast::format overcast::baker nlohmann_json::nlohmann_json
  LABELS "quality;vulkan")
target_compile_definitions(quality_tests PRIVATE OVERCAST_HAVE_VULKAN=$<BOOL:${OVERCAST_VULKAN}>)
target_include_directories(quality_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
add_dependencies(quality_tests overcast)
