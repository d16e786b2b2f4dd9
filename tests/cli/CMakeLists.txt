# Tests of the overcast CLI (tools/overcast). Two kinds:
#  - cli_tools_tests: unit tests of the overcast_tools library (tools/CMakeLists.txt: budget
#    parsing, audit accounting, SVG, interchange parsing, conversion, the CLI option helpers);
#  - cli_e2e_tests: the built binary run end to end on small inputs the tests write themselves,
#    checking exit codes, messages and that failed commands leave no output file.
set(OVERCAST_TOOLS_DIR ${PROJECT_SOURCE_DIR}/tools/overcast)
overcast_add_gtest(NAME cli_tools_tests
  SOURCES unit_audit_test.cpp unit_budget_test.cpp unit_cli_common_test.cpp unit_compare_test.cpp unit_memory_test.cpp
          unit_report_test.cpp unit_svg_interchange_test.cpp
  LIBS overcast_tools)
target_include_directories(cli_tools_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# open_bake / build_render_scene (render_scene.cpp, a part of the tool): the render path reads the
# bake's records in place.
overcast_add_gtest(NAME cli_render_scene_tests
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/unit_render_scene_test.cpp ${OVERCAST_TOOLS_DIR}/render_scene.cpp
  LIBS TinyGLTF::TinyGLTF overcast_tools overcast::render overcast::baker)

# The exit-code table (cli_common.cpp) against every module's codes and the README.
overcast_add_gtest(NAME cli_exit_code_tests SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/unit_exit_codes_test.cpp
  LIBS overcast_tools overcast::baker overcast::render)

# The one way these tests run the tool (run_overcast, Child) and their fixtures: e2e_support.
add_library(overcast_cli_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/e2e_support.cpp)
target_include_directories(overcast_cli_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(overcast_cli_test_support
  PUBLIC overcast::codec overcast::format nlohmann_json::nlohmann_json GTest::gtest
  PRIVATE overcast_test_warnings)
target_compile_definitions(overcast_cli_test_support PRIVATE OVERCAST_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(overcast_cli_test_support overcast)

overcast_add_gtest(NAME cli_e2e_tests
  SOURCES e2e_arguments_test.cpp e2e_audit_test.cpp e2e_bake_test.cpp e2e_convert_gltf_test.cpp e2e_convert_test.cpp
          e2e_crash_test.cpp e2e_demo_export_test.cpp e2e_generate_test.cpp e2e_hostile_input_test.cpp
          e2e_inspect_validate_test.cpp e2e_merge_test.cpp e2e_report_test.cpp e2e_mesh_lighting_test.cpp
          e2e_sample_test.cpp e2e_play_test.cpp
  LIBS overcast_cli_test_support overcast::codec overcast::format overcast::runtime overcast::baker
       overcast::scenes nlohmann_json::nlohmann_json)
# e2e_bake_test.cpp builds its scenes with the baker tests' scene builders.
target_include_directories(cli_e2e_tests PRIVATE ${OVERCAST_TOOLS_DIR} ${PROJECT_SOURCE_DIR}/tests/baker
  ${PROJECT_SOURCE_DIR}/tests/support)
# A full disk for the atomic writer without root or a small file system: an LD_PRELOAD shim
# whose write()/fsync() on temporary files fail (e2e_crash_test.cpp).
add_library(overcast_full_disk_preload MODULE ${CMAKE_CURRENT_SOURCE_DIR}/full_disk_preload.cpp)
target_link_libraries(overcast_full_disk_preload PRIVATE ${CMAKE_DL_LIBS} overcast_test_warnings)
target_compile_definitions(cli_e2e_tests PRIVATE
  OVERCAST_FULL_DISK_PRELOAD="$<TARGET_FILE:overcast_full_disk_preload>"
  OVERCAST_HAVE_VULKAN=$<BOOL:${OVERCAST_VULKAN}>)
add_dependencies(cli_e2e_tests overcast_full_disk_preload)
# The crash-consistency test with many more kills (e2e_crash_test.cpp), label "long".
overcast_add_gtest(NAME cli_crash_long_tests SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/e2e_crash_test.cpp
  LIBS overcast_cli_test_support LABELS long)
target_include_directories(cli_crash_long_tests PRIVATE ${OVERCAST_TOOLS_DIR})
target_compile_definitions(cli_crash_long_tests PRIVATE OVERCAST_CRASH_LONG=1)

# export: the written .glb must pass the Khronos glTF-Validator (npm package gltf-validator).
# The script exits 77 (skip) when the validator is not installed.
add_test(NAME cli.export.gltf_validator
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_gltf_validator.sh ${PROJECT_BINARY_DIR}/bin/overcast
          ${CMAKE_CURRENT_BINARY_DIR}/gltf_validator)
set_tests_properties(cli.export.gltf_validator PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 300)
# generate city: the procedural district as written must pass it too.
add_test(NAME cli.generate.gltf_validator
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_gltf_validator.sh ${PROJECT_BINARY_DIR}/bin/overcast
          ${CMAKE_CURRENT_BINARY_DIR}/gltf_validator_city city)
set_tests_properties(cli.generate.gltf_validator PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 300)

# report: the page opens in headless Chromium (Debian's, driven by the npm package playwright-core)
# from file:// with networking off, without console errors, every image decoded; the screenshot is
# left in the build tree (report_browser/report.png). Label "browser", part of the default suite;
# the script exits 77 (skip) when Chromium or playwright-core is missing.
add_test(NAME cli.report.browser
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser_report.sh ${PROJECT_BINARY_DIR}/bin/overcast
          ${CMAKE_CURRENT_BINARY_DIR}/report_browser)
set_tests_properties(cli.report.browser PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300)
