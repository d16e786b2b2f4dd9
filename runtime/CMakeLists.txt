# runtime: what an engine links. Streaming pool, probe lighting, CPU reference shading.
overcast_add_module(NAME runtime DEPENDS codec format PUBLIC_LIBS Threads::Threads)
# runtime/vulkan (the Vulkan backend of render) is added by the top level, after render.
