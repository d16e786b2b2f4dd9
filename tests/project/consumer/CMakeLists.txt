cmake_minimum_required(VERSION 3.25)
project(overcast_consumer CXX)
# OVERCAST_CONSUMER_COMPONENTS: what to ask the package for (empty: everything installed).
set(OVERCAST_CONSUMER_COMPONENTS "" CACHE STRING "components to find")
if(OVERCAST_CONSUMER_COMPONENTS)
  find_package(overcast 0.1 CONFIG REQUIRED COMPONENTS ${OVERCAST_CONSUMER_COMPONENTS})
else()
  find_package(overcast 0.1 CONFIG REQUIRED)
endif()
# A runtime-only consumer gets the runtime and what it is built on, nothing more.
if(OVERCAST_CONSUMER_COMPONENTS STREQUAL "runtime")
  foreach(t overcast::baker overcast::render overcast::vulkan overcast::backends)
    if(TARGET ${t})
      message(FATAL_ERROR "asked for the runtime component only, but ${t} was loaded")
    endif()
  endforeach()
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE overcast::runtime)
# With the backends component, the factory from the package: the CPU backend renders a triangle,
# and auto answers with one backend or the other.
if(TARGET overcast::backends)
  add_executable(consumer_backends backends_main.cpp)
  target_link_libraries(consumer_backends PRIVATE overcast::backends)
endif()
# With the Vulkan component, the installed shaders build on their own: every stage compiles from
# share/overcast/shaders with only the package's include folders, and spirv-val accepts it.
if(TARGET overcast::vulkan)
  find_program(GLSLC glslc REQUIRED)
  find_program(SPIRV_VAL spirv-val REQUIRED)
  set(spv "")
  foreach(stage decode_luminance.comp gbuffer.frag gbuffer.vert shade.comp)
    if(NOT EXISTS ${overcast_SHADER_DIR}/${stage} OR NOT EXISTS ${overcast_SHADER_DIR}/spirv/${stage}.spv)
      message(FATAL_ERROR "the package lacks the shader ${stage} or its SPIR-V (${overcast_SHADER_DIR})")
    endif()
    set(includes "")
    foreach(dir IN LISTS overcast_SHADER_INCLUDE_DIRS)
      list(APPEND includes -I${dir})
    endforeach()
    add_custom_command(OUTPUT ${stage}.spv
      COMMAND ${GLSLC} --target-env=vulkan1.2 -Werror ${includes} -o ${stage}.spv ${overcast_SHADER_DIR}/${stage}
      COMMAND ${SPIRV_VAL} --target-env vulkan1.2 ${stage}.spv
      DEPENDS ${overcast_SHADER_DIR}/${stage} VERBATIM)
    list(APPEND spv ${CMAKE_CURRENT_BINARY_DIR}/${stage}.spv)
  endforeach()
  add_custom_target(installed_shaders ALL DEPENDS ${spv})
endif()
