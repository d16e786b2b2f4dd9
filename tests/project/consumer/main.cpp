// An engine-side consumer of the installed overcast package, and the engine loop runtime/README.md
// shows (the part between the engine-loop markers is the README's, checked equal by the test
// project.runtime_readme_loop). It links only the runtime component (find_package(overcast
// COMPONENTS runtime)), writes a three-cell level in memory with the format module, then runs the
// loop: the World streams cells on its worker around a moving camera, a moving object is
// re-evaluated and its atlas block uploaded to a mirror of the 7 RGBA32F GPU textures, and the
// resident cells' meshes are read with their lighting mode and vertex records. Afterwards it
// checks the mirror against the atlas and the lighting against the uniform sky's closed form.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/base/result.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/format/version.hpp>
#include <overcast/runtime/world.hpp>
#include <overcast/version.hpp>

namespace oc = overcast;

namespace {
constexpr float kCell = 16.0f;
constexpr int kCells = 3;
constexpr std::uint32_t kVerticesPerMesh = 4;

// Three 16 m cells along x; probes every 2 m at y = 1 under a uniform sky of radiance 1 (irradiance
// pi on any face); one mesh per cell, lit by its vertices in even cells and by probes in odd ones.
std::vector<std::byte> make_level() {
  oc::codec::Sh3Rgb sky;
  sky.c[0] = glm::vec3(std::sqrt(4.0f * oc::codec::kPi));
  oc::format::BakeData d;
  d.layout.kind = static_cast<std::uint32_t>(oc::format::ProbeLayoutKind::kExplicit);
  d.streaming.cell_size = kCell;
  for (int c = 0; c < kCells; ++c) {
    oc::format::StreamingCell cell;
    cell.coord[0] = c;
    cell.first_probe = static_cast<std::uint32_t>(d.probes.size());
    cell.first_mesh = static_cast<std::uint32_t>(c);
    cell.mesh_count = 1;
    cell.first_vertex = d.vertices.size();
    cell.vertex_count = kVerticesPerMesh;
    for (int i = 0; i < 8; ++i) {
      oc::format::ProbePosition p;
      p.position[0] = kCell * static_cast<float>(c) + 1.0f + 2.0f * static_cast<float>(i);
      p.position[1] = 1.0f;
      d.probes.push_back(p);
      d.probe_sh.push_back(oc::codec::encode_probe_sh(sky));
    }
    cell.probe_count = 8;
    cell.bounds_min[0] = kCell * static_cast<float>(c) + 1.0f;
    cell.bounds_max[0] = kCell * static_cast<float>(c) + 15.0f;
    cell.bounds_min[1] = cell.bounds_max[1] = 1.0f;
    d.cells.push_back(cell);
    oc::format::MeshEntry mesh;
    mesh.gltf_node = static_cast<std::uint32_t>(c);
    mesh.vertex_count = kVerticesPerMesh;
    mesh.first_vertex = cell.first_vertex;
    mesh.cell = static_cast<std::uint32_t>(c);
    d.meshes.push_back(mesh);
    for (std::uint32_t v = 0; v < kVerticesPerMesh; ++v) d.vertices.push_back({0x100u * v + static_cast<std::uint32_t>(c)});
    d.mesh_lighting.push_back(c % 2 ? oc::format::MeshLighting::kProbes : oc::format::MeshLighting::kVertex);
  }
  d.layout.probe_count = static_cast<std::uint32_t>(d.probes.size());
  d.streaming.cell_count = kCells;
  auto sections = oc::format::bake_sections(d);
  if (!sections) return std::printf("bake_sections: %s\n", oc::format::to_string(sections.error()).c_str()), std::vector<std::byte>{};
  auto bytes = oc::format::write_container(*sections);
  if (!bytes) return std::printf("write_container: %s\n", oc::format::to_string(bytes.error()).c_str()), std::vector<std::byte>{};
  return *bytes;
}

// What stands in for the GPU: the 7 RGBA32F 3D textures of the atlas' extent, written block by
// block as an engine's vkCmdCopyBufferToImage of a 2x2x2 region would.
struct AtlasTextures {
  std::uint32_t width = 0, height = 0, depth = 0;
  std::vector<float> planes[oc::runtime::kGpuTexelPlanes];
  std::size_t uploads = 0;
  explicit AtlasTextures(const oc::runtime::VolumeAtlas& atlas)
      : width(atlas.width()), height(atlas.height()), depth(atlas.depth()) {
    for (auto& p : planes) p.assign(std::size_t{width} * height * depth * 4, 0.0f);
  }
  void upload(const std::array<std::uint32_t, 3>& origin, const std::array<oc::runtime::GpuTexel, 8>& block) {
    for (int k = 0; k < 8; ++k) {
      const std::size_t x = origin[0] + (k & 1), y = origin[1] + ((k >> 1) & 1), z = origin[2] + ((k >> 2) & 1);
      const std::size_t texel = x + width * (y + std::size_t{height} * z);
      for (std::size_t t = 0; t < oc::runtime::kGpuTexelPlanes; ++t)
        std::memcpy(&planes[t][texel * 4], block[static_cast<std::size_t>(k)].data() + 4 * t, 4 * sizeof(float));
    }
    ++uploads;
  }
};

oc::runtime::Obb crate_box_at(int frame) {
  oc::runtime::Obb box;
  box.center = glm::vec3(2.0f + 0.5f * static_cast<float>(frame / 4), 1.0f, 0.5f);  // moves every 4th frame
  box.half_extents = glm::vec3(0.5f);
  return box;
}
glm::vec3 camera_at(int frame) { return {0.4f * static_cast<float>(frame), 1.7f, 0.0f}; }

void present_frame() { std::this_thread::sleep_for(std::chrono::milliseconds(2)); }

int fail(const std::string& what) {
  std::printf("consumer: %s\n", what.c_str());
  return 1;
}
}  // namespace

int main() {
  const std::vector<std::byte> level = make_level();
  if (level.empty()) return 1;
  const std::uint64_t budget = 4ull << 20;
  const int frames = 100;
  std::size_t drawn = 0, probe_lit = 0, lit_frames = 0;
  // engine-loop:begin
  namespace rt = overcast::runtime;
  rt::WorldOptions options;
  options.budget_bytes = budget;  // hard cap: fixed bytes (atlas, index) + resident cells
  options.atlas_blocks = 64;      // probe-lit (dynamic) objects
  auto opened = rt::World::from_memory(level, options);  // or rt::World::open("level.ovc", options)
  if (!opened) return fail(opened.error().message);     // typed; names the file
  rt::World& world = **opened;

  AtlasTextures gpu(world.atlas());  // 7 RGBA32F 3D textures of the atlas' width x height x depth
  const rt::ObjectId crate = world.add_object(crate_box_at(0)).value();  // kAtlasFull when full
  std::vector<std::uint32_t> changed;

  for (int frame = 0; frame < frames; ++frame) {
    world.update(camera_at(frame), 12.0f);  // wanted cells within 12 m; they load on the worker
    if (!world.set_object_box(crate, crate_box_at(frame))) return fail("unknown object");  // no-op unless moved
    world.update_objects();                  // re-evaluates the objects that moved, 8 corners each
    world.take_changed_blocks(changed);      // upload only these 2x2x2 blocks
    for (std::uint32_t b : changed) gpu.upload(world.atlas().block_origin(b), world.atlas().gpu_block(b));
    for (std::uint32_t c : world.resident_cells()) {  // what the renderer may draw this frame
      const rt::CellInfo cell = world.cell(c).value();
      for (std::uint32_t m = cell.first_mesh; m < cell.first_mesh + cell.mesh_count; ++m) {
        const rt::MeshInfo mesh = world.mesh(m).value();  // lighting mode, vertex records in place
        if (mesh.lighting == overcast::format::MeshLighting::kProbes) ++probe_lit;  // per-pixel static lookup
        drawn += mesh.vertices.size();                                              // else hybrid vertex lighting
      }
    }
    // Static geometry, per pixel or per vertex: the lookup both backends and `overcast sample` use
    // (kNotResident until a cell has loaded).
    if (world.static_irradiance(camera_at(frame), {0.0f, 1.0f, 0.0f})) ++lit_frames;
    present_frame();  // the engine renders and presents (here: 2 ms)
  }
  // engine-loop:end

  // Checks. The last frame's loads finish; the crate is evaluated from resident probes.
  world.wait_idle();
  world.update_objects();
  world.take_changed_blocks(changed);
  for (std::uint32_t b : changed) gpu.upload(world.atlas().block_origin(b), world.atlas().gpu_block(b));
  if (world.atlas().dirty(crate)) return fail("the crate still has no resident probes");
  const auto block = static_cast<std::uint32_t>(world.atlas().block_of(crate));
  const auto origin = world.atlas().block_origin(block);
  const auto want = world.atlas().gpu_block(block);
  AtlasTextures expect(world.atlas());
  expect.upload(origin, want);
  for (std::size_t t = 0; t < rt::kGpuTexelPlanes; ++t)
    if (expect.planes[t] != gpu.planes[t]) return fail("the uploaded atlas differs from the atlas");
  // The crate moved on 25 of the 100 frames: no more uploads than evaluations.
  if (gpu.uploads > world.atlas().stats().evaluations) return fail("uploads without an evaluation");
  const auto st = world.streaming().stats();
  if (st.resident_bytes > budget) return fail("over budget");
  if (drawn == 0 || probe_lit == 0) return fail("no resident mesh was drawn");
  if (lit_frames == 0) return fail("no frame found a resident probe");
  auto floor_light = world.static_irradiance({20.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
  if (!floor_light) return fail(floor_light.error().message);
  const float E = rt::irradiance(world.atlas().sample(crate, crate_box_at(frames - 1).center).value(), {0, 1, 0}).y;
  std::printf("overcast %s, container %d.%d, floor E=%f, crate E=%f, %zu uploads, %zu vertices drawn, %zu lit frames\n",
              oc::kToolVersion, oc::format::kContainerVersionMajor, oc::format::kContainerVersionMinor,
              static_cast<double>(floor_light->y), static_cast<double>(E), gpu.uploads, drawn, lit_frames);
  // The 24-byte record quantises the SH: within 1% of pi.
  const float pi = oc::codec::kPi;
  return std::fabs(floor_light->y - pi) < 0.01f * pi && std::fabs(E - pi) < 0.01f * pi ? 0 : 1;
}
