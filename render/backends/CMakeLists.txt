# backends: the backend factory (open_renderer: auto | cpu | vulkan), above render's CPU backend
# and, with OVERCAST_VULKAN=ON, render/vulkan. Built with and without Vulkan.
set(backend_deps codec format runtime render)
if(OVERCAST_VULKAN)
  list(APPEND backend_deps vulkan)
endif()
overcast_add_module(NAME backends
  SOURCES src/open_renderer.cpp
  DEPENDS ${backend_deps})
target_compile_definitions(overcast_backends PRIVATE OVERCAST_HAVE_VULKAN=$<BOOL:${OVERCAST_VULKAN}>)
