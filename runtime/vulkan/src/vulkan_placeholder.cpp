// Placeholder translation unit so the vulkan library exists before its first real source lands.
namespace overcast::vulkan::detail {
int placeholder_vulkan() { return 0; }
}  // namespace overcast::vulkan::detail
