# Tests of the overcast CLI (tools/overcast). Two kinds:
#  - cli_tools_tests: unit tests of the tools_*.cpp pieces, compiled in directly (budget parsing,
#    audit accounting, SVG, interchange parsing, conversion);
#  - cli_e2e_tests: the built binary run end to end on small inputs the tests write themselves,
#    checking exit codes, messages and that failed commands leave no output file.
set(OVERCAST_TOOLS_DIR ${PROJECT_SOURCE_DIR}/tools/overcast)
file(GLOB CLI_TOOLS_PIECES CONFIGURE_DEPENDS ${OVERCAST_TOOLS_DIR}/tools_*.cpp)
file(GLOB CLI_UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit_*_test.cpp)
overcast_add_gtest(NAME cli_tools_tests SOURCES ${CLI_UNIT_SOURCES} ${CLI_TOOLS_PIECES}
  ${OVERCAST_TOOLS_DIR}/render_scene.cpp
  LIBS TinyGLTF::TinyGLTF overcast::codec overcast::format overcast::runtime overcast::render overcast::baker
    nlohmann_json::nlohmann_json)
target_include_directories(cli_tools_tests PRIVATE ${OVERCAST_TOOLS_DIR})

file(GLOB CLI_E2E_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e_*_test.cpp)
if(CLI_E2E_SOURCES)
  overcast_add_gtest(NAME cli_e2e_tests SOURCES ${CLI_E2E_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/e2e_support.cpp
    LIBS overcast::codec overcast::format overcast::runtime nlohmann_json::nlohmann_json)
  target_include_directories(cli_e2e_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${OVERCAST_TOOLS_DIR})
  add_dependencies(cli_e2e_tests overcast)
  # A full disk for the atomic writer without root or a small file system: an LD_PRELOAD shim
  # whose write()/fsync() on temporary files fail (e2e_crash_test.cpp).
  add_library(overcast_full_disk_preload MODULE ${CMAKE_CURRENT_SOURCE_DIR}/full_disk_preload.cpp)
  target_link_libraries(overcast_full_disk_preload PRIVATE ${CMAKE_DL_LIBS} overcast_test_warnings)
  target_compile_definitions(cli_e2e_tests PRIVATE
    OVERCAST_FULL_DISK_PRELOAD="$<TARGET_FILE:overcast_full_disk_preload>")
  add_dependencies(cli_e2e_tests overcast_full_disk_preload)
  # The crash-consistency test with many more kills (e2e_crash_test.cpp), label "long".
  overcast_add_gtest(NAME cli_crash_long_tests
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/e2e_crash_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/e2e_support.cpp
    LIBS overcast::codec overcast::format nlohmann_json::nlohmann_json LABELS long)
  target_include_directories(cli_crash_long_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${OVERCAST_TOOLS_DIR})
  target_compile_definitions(cli_crash_long_tests PRIVATE OVERCAST_CRASH_LONG=1)
  add_dependencies(cli_crash_long_tests overcast)
endif()

# export: the written .glb must pass the Khronos glTF-Validator (npm package gltf-validator).
# The script exits 77 (skip) when the validator is not installed.
add_test(NAME cli.export.gltf_validator
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_gltf_validator.sh ${PROJECT_BINARY_DIR}/bin/overcast
          ${CMAKE_CURRENT_BINARY_DIR}/gltf_validator)
set_tests_properties(cli.export.gltf_validator PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 300)
