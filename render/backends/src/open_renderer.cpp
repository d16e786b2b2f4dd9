#include <overcast/backends/open_renderer.hpp>

#include <utility>

#if OVERCAST_HAVE_VULKAN
#include <overcast/vulkan/vulkan_backend.hpp>
#endif

namespace overcast::backends {

std::string_view name(Backend backend) {
  switch (backend) {
    case Backend::kAuto: return "auto";
    case Backend::kCpu: return "cpu";
    case Backend::kVulkan: return "vulkan";
  }
  return "auto";
}

render::Result<Backend> parse_backend(std::string_view text) {
  for (const Backend b : {Backend::kAuto, Backend::kCpu, Backend::kVulkan})
    if (text == name(b)) return b;
  return render::Error{render::ErrorCode::kInvalidArgument,
                       "unknown backend '" + std::string(text) + "' (auto, cpu or vulkan)"};
}

bool has_vulkan_backend() { return OVERCAST_HAVE_VULKAN != 0; }

namespace {

render::Result<std::unique_ptr<render::Renderer>> open_vulkan(const BackendOptions& options) {
#if OVERCAST_HAVE_VULKAN
  vulkan::VulkanOptions vo;
  vo.device = options.device;
  vo.validation = options.validation;
  vo.host_import = options.host_import;
  return vulkan::make_vulkan_renderer(vo);
#else
  (void)options;
  return render::Error{render::ErrorCode::kNoDevice, "this build has no Vulkan backend (built with OVERCAST_VULKAN=OFF)"};
#endif
}

}  // namespace

render::Result<OpenedRenderer> open_renderer(const BackendOptions& options) {
  OpenedRenderer out;
  if (options.backend != Backend::kCpu) {
    auto r = open_vulkan(options);
    if (r) {
      out.renderer = std::move(*r);
      return out;
    }
    if (options.backend == Backend::kVulkan) return r.error();
    out.fallback_reason = r.error().message;
  }
  out.renderer = render::make_cpu_renderer();
  return out;
}

}  // namespace overcast::backends
