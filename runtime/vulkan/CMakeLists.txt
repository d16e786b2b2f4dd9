# vulkan: the headless Vulkan shading backend, fed by the runtime.
overcast_add_module(NAME vulkan DEPENDS codec format runtime PRIVATE_LIBS Vulkan::Vulkan)
