// Placeholder translation unit so the baker library exists before its first real source lands.
namespace overcast::baker::detail {
int placeholder_baker() { return 0; }
}  // namespace overcast::baker::detail
