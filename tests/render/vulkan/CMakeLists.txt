# Tests of the Vulkan backend (render/vulkan). Vulkan tests run on whatever device the loader offers (lavapipe in
# CI) and skip, saying so, only when there is none.
# overcast::runtime: the CPU reference is checked against the runtime shading functions.
overcast_add_gtest(NAME vulkan_tests
  SOURCES device_test.cpp features_test.cpp render_command_test.cpp render_compare_test.cpp shader_constants_test.cpp
          zerocopy_test.cpp external_device_test.cpp residency_vulkan_test.cpp shading_steps_test.cpp
  LIBS overcast::vulkan overcast::runtime
  LABELS unit vulkan)
target_include_directories(vulkan_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/render
                           ${PROJECT_SOURCE_DIR}/tests/support)
# external_device_test.cpp creates Vulkan objects as an engine does (`VkFooInfo info{VK_STRUCTURE_...}`,
# the rest zeroed: the idiom the backend itself is built with).
set_source_files_properties(external_device_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-missing-field-initializers)
target_compile_definitions(vulkan_tests PRIVATE
  OVERCAST_SHADER_GEN_DIR="${CMAKE_BINARY_DIR}/render/vulkan/generated")

# Every shader module passes spirv-val (the build already refuses invalid ones; this keeps the
# check visible in the test report).
get_property(spirv_modules GLOBAL PROPERTY OVERCAST_VULKAN_SPIRV)
foreach(spv IN LISTS spirv_modules)
  get_filename_component(name ${spv} NAME_WE)
  get_filename_component(stage ${spv} NAME)
  string(REPLACE ".spv" "" stage ${stage})
  add_test(NAME vulkan.spirv_val.${stage} COMMAND ${SPIRV_VAL} --target-env vulkan1.2 ${spv})
  set_tests_properties(vulkan.spirv_val.${stage} PROPERTIES LABELS unit)
endforeach()

# render_command_test runs the overcast binary (bake + render) with the CLI tests' runner.
target_link_libraries(vulkan_tests PRIVATE overcast_cli_test_support)
add_dependencies(vulkan_tests overcast)
