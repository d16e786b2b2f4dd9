# vulkan: the headless Vulkan shading backend of render (render/CMakeLists.txt adds it with
# OVERCAST_VULKAN=ON).
#
# Shaders: render/vulkan/shaders/*.{vert,frag,comp} are compiled with glslc at build time, every
# module is checked with spirv-val (a failure fails the build; tests/render/vulkan also runs
# spirv-val as CTest tests), and embedded in the library as uint32 arrays. They include one
# generated header, overcast_constants.glsl, made from the codec's constants_*.hpp,
# constants_shading.hpp and the backend's private src/frame_features.hpp by
# cmake/GenerateShaderConstants.cmake, and the frame block's layout, shaders/frame_ubo.def.
set(OVERCAST_SHADER_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${OVERCAST_SHADER_GEN_DIR}/glsl ${OVERCAST_SHADER_GEN_DIR}/spv)

set(OVERCAST_CONSTANT_HEADERS
  ${PROJECT_SOURCE_DIR}/codec/include/overcast/codec/constants_occlusion.hpp
  ${PROJECT_SOURCE_DIR}/codec/include/overcast/codec/constants_probe_sh.hpp
  ${PROJECT_SOURCE_DIR}/codec/include/overcast/codec/constants_vertex_luminance.hpp
  ${PROJECT_SOURCE_DIR}/render/include/overcast/render/constants_shading.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/frame_features.hpp)
list(JOIN OVERCAST_CONSTANT_HEADERS "|" constant_inputs)
set(constants_glsl ${OVERCAST_SHADER_GEN_DIR}/glsl/overcast_constants.glsl)
add_custom_command(
  OUTPUT ${constants_glsl}
  COMMAND ${CMAKE_COMMAND} "-DINPUTS=${constant_inputs}" -DOUTPUT=${constants_glsl}
          -P ${PROJECT_SOURCE_DIR}/cmake/GenerateShaderConstants.cmake
  DEPENDS ${OVERCAST_CONSTANT_HEADERS} ${PROJECT_SOURCE_DIR}/cmake/GenerateShaderConstants.cmake
  COMMENT "Generating overcast_constants.glsl"
  VERBATIM)

set(OVERCAST_SHADERS
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/decode_luminance.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gbuffer.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gbuffer.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/shade.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/shading_steps.comp)
set(OVERCAST_SHADER_INCLUDES
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/frame_ubo.def
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/masking.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/shading.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/vertex_luminance.glsl)
set(spv_files "")
set(inc_files "")
foreach(src IN LISTS OVERCAST_SHADERS)
  get_filename_component(name ${src} NAME)
  set(spv ${OVERCAST_SHADER_GEN_DIR}/spv/${name}.spv)
  set(inc ${OVERCAST_SHADER_GEN_DIR}/spv/${name}.inc)
  set(glslc_args --target-env=vulkan1.2 -O -Werror -I${OVERCAST_SHADER_GEN_DIR}/glsl
                 -I${CMAKE_CURRENT_SOURCE_DIR}/shaders)
  add_custom_command(
    OUTPUT ${spv} ${inc}
    COMMAND ${GLSLC} ${glslc_args} -o ${spv} ${src}
    COMMAND ${SPIRV_VAL} --target-env vulkan1.2 ${spv}
    COMMAND ${GLSLC} ${glslc_args} -mfmt=num -o ${inc} ${src}
    DEPENDS ${src} ${constants_glsl} ${OVERCAST_SHADER_INCLUDES}
    COMMENT "glslc + spirv-val ${name}"
    VERBATIM)
  list(APPEND spv_files ${spv})
  list(APPEND inc_files ${inc})
endforeach()
add_custom_target(overcast_vulkan_shaders DEPENDS ${spv_files} ${inc_files})
set_property(GLOBAL PROPERTY OVERCAST_VULKAN_SPIRV ${spv_files})

overcast_add_module(NAME vulkan
  SOURCES
    src/vk_compute.cpp
    src/vk_context.cpp
    src/vk_decode.cpp
    src/vk_pipelines.cpp
    src/vk_renderer.cpp
    src/vk_renderer_frame.cpp
    src/vk_renderer_scene.cpp
    src/vk_shading_steps.cpp
  DEPENDS codec format runtime render
  PUBLIC_LIBS glm::glm Vulkan::Vulkan)  # external_device.hpp names the engine's Vulkan handles
add_dependencies(overcast_vulkan overcast_vulkan_shaders)
# The package carries the shaders for an engine that renders with its own Vulkan code: the GLSL
# sources, their include files (frame_ubo.def and the generated overcast_constants.glsl among them)
# in share/overcast/shaders,
# and the validated SPIR-V the library embeds in share/overcast/shaders/spirv. overcastConfig.cmake
# names them: overcast_SHADER_DIR, overcast_SHADER_INCLUDE_DIRS (for glslc -I).
install(FILES ${OVERCAST_SHADERS} ${OVERCAST_SHADER_INCLUDES} ${constants_glsl}
        DESTINATION ${CMAKE_INSTALL_DATADIR}/overcast/shaders)
install(FILES ${spv_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/overcast/shaders/spirv)
# Private: the embedded SPIR-V, the frame layout (shaders/frame_ubo.def) and render's internal
# frame.hpp (camera matrices and the atlas layout both backends use).
target_include_directories(overcast_vulkan PRIVATE ${OVERCAST_SHADER_GEN_DIR}/spv ${CMAKE_CURRENT_SOURCE_DIR}/shaders
                                               ${PROJECT_SOURCE_DIR}/render/src)
# Vulkan structs are initialized as `VkFooInfo info{VK_STRUCTURE_TYPE_FOO}` (the rest zeroed),
# the idiom every Vulkan code base uses; that warning would force listing every field.
target_compile_options(overcast_vulkan PRIVATE -Wno-missing-field-initializers)

