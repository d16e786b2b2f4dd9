# render: the renderer interface, the CPU backend, the scene checks, the shading model both
# backends implement, and image I/O. Builds without Vulkan; render/vulkan/ is its Vulkan backend.
overcast_add_module(NAME render
  SOURCES
    src/cpu_renderer.cpp
    src/frame.cpp
    src/image_io.cpp
    src/residency.cpp
    src/scene.cpp
    src/shading_model.cpp
  DEPENDS codec format runtime
  PUBLIC_LIBS glm::glm
  PRIVATE_LIBS OpenEXR::OpenEXR PkgConfig::STB)
if(OVERCAST_VULKAN)
  add_subdirectory(vulkan)
endif()
add_subdirectory(backends)
