# runtime: what an engine links. Streaming pool, probe lighting, CPU reference shading.
overcast_add_module(NAME runtime DEPENDS codec format PUBLIC_LIBS Threads::Threads)
if(OVERCAST_VULKAN)
  add_subdirectory(vulkan)
endif()
