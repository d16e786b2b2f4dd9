// A tiny engine-side consumer of the installed overcast package: it links only the runtime
// component (find_package(overcast COMPONENTS runtime)), writes a one-cell bake in memory with the
// format module, opens it as an engine would and reads the irradiance under a uniform sky.
#include <cmath>
#include <cstdio>
#include <vector>

#include <overcast/base/result.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/format/version.hpp>
#include <overcast/runtime/world.hpp>
#include <overcast/version.hpp>

namespace oc = overcast;

int main() {
  // Radiance L = 1 everywhere: irradiance pi on any face.
  oc::codec::Sh3Rgb sky;
  sky.c[0] = glm::vec3(std::sqrt(4.0f * oc::codec::kPi));
  oc::format::BakeData d;
  d.layout.kind = static_cast<std::uint32_t>(oc::format::ProbeLayoutKind::kGrid);
  d.layout.dims[0] = 2;
  d.layout.dims[1] = 1;
  d.layout.dims[2] = 1;
  d.layout.probe_count = 2;
  oc::format::StreamingCell cell;
  cell.probe_count = 2;
  cell.bounds_max[0] = 1.0f;
  for (int i = 0; i < 2; ++i) {
    oc::format::ProbePosition p;
    p.position[0] = static_cast<float>(i);
    d.probes.push_back(p);
    d.probe_sh.push_back(oc::codec::encode_probe_sh(sky));
  }
  d.cells.push_back(cell);
  auto sections = oc::format::bake_sections(d);
  if (!sections) return std::printf("bake_sections: %s\n", oc::format::to_string(sections.error()).c_str()), 1;
  auto bytes = oc::format::write_container(*sections);
  if (!bytes) return std::printf("write_container: %s\n", oc::format::to_string(bytes.error()).c_str()), 1;
  oc::runtime::WorldOptions options;
  options.worker_thread = false;
  auto world = oc::runtime::World::from_memory(*bytes, options);
  if (!world) return std::printf("World: %s\n", world.error().message.c_str()), 1;
  (*world)->update_all();
  auto e = (*world)->irradiance({0.5f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
  if (!e) return std::printf("irradiance: %s\n", e.error().message.c_str()), 1;
  std::printf("overcast %s, container %d.%d, E=%f\n", oc::kToolVersion, oc::format::kContainerVersionMajor,
              oc::format::kContainerVersionMinor, static_cast<double>(e->y));
  // The 24-byte record quantises the SH: within 1% of pi.
  return std::fabs(e->y - oc::codec::kPi) < 0.01f * oc::codec::kPi ? 0 : 1;
}
