# The lighting quality suite (label quality): generated scenes baked, rendered and compared with
# the path-traced reference through the overcast binary. Also labelled vulkan: the binary loads
# Mesa's driver, whose leaks at unload LeakSanitizer cannot be told about (tools/test.sh).
# It runs the tool with the CLI tests' runner (tests/cli/e2e_support.hpp).
overcast_add_gtest(NAME quality_tests
  SOURCES quality_test.cpp
  LIBS overcast_cli_test_support overcast::codec overcast::format overcast::baker overcast::render overcast_tools
       nlohmann_json::nlohmann_json
  LABELS "quality;vulkan")
target_compile_definitions(quality_tests PRIVATE OVERCAST_HAVE_VULKAN=$<BOOL:${OVERCAST_VULKAN}>)
add_dependencies(quality_tests overcast)
# The split quads and boxes of the baker tests' scene builders.
target_include_directories(quality_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/baker)
