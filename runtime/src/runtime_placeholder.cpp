// Placeholder translation unit so the runtime library exists before its first real source lands.
namespace overcast::runtime::detail {
int placeholder_runtime() { return 0; }
}  // namespace overcast::runtime::detail
