// Placeholder translation unit so the format library exists before its first real source lands.
namespace overcast::format::detail {
int placeholder_format() { return 0; }
}  // namespace overcast::format::detail
