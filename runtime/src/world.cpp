#include <overcast/runtime/world.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include <glm/common.hpp>

#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>

namespace overcast::runtime {

namespace {
constexpr std::uint64_t kPage = 4096;

Error bad(const std::string& where, const std::string& what) {
  return Error{Errc::kBadContainer, where + ": " + what};
}

// Reads the 4 KiB pages of a mapped range once, on the worker, so the engine thread does not take
// the page faults later.
void touch_pages(std::span<const std::byte> bytes) {
  volatile std::uint8_t sink = 0;
  for (std::size_t i = 0; i < bytes.size(); i += kPage) sink = sink ^ static_cast<std::uint8_t>(bytes[i]);
  if (!bytes.empty()) sink = sink ^ static_cast<std::uint8_t>(bytes.back());
  (void)sink;
}
}  // namespace

struct World::Impl final : CellLoader {
  std::string name;
  std::optional<format::Container> container;
  std::optional<format::LightingView> view;  // spans into the container, or its own decoded zstd sections
  Residency residency;
  bool layout_in_place = true, sh_in_place = true;
  format::ProbeLayoutHeader layout;
  ProbeData probes;
  std::span<const format::MeshEntry> meshes;
  std::span<const codec::VertexLuminanceRecord> vertices;
  bool probes_in_place = true, occlusion_in_place = true, meshes_in_place = true, vertices_in_place = true;
  struct Cell {
    std::uint32_t first_probe = 0, probe_count = 0, first_mesh = 0, mesh_count = 0;
    std::uint64_t first_vertex = 0, vertex_count = 0;
    glm::vec3 lo{0.0f}, hi{0.0f};  // of the cell's probes (what queries prune with)
  };
  std::vector<Cell> cells;
  std::vector<ProbeIndex> index;
  std::vector<std::uint32_t> resident;  // engine thread
  std::optional<VolumeAtlas> atlas;
  std::unique_ptr<StreamingPool> pool;  // last: destroyed first, while the loader's data lives

  ~Impl() override { pool.reset(); }

  Result<void> load(std::uint32_t c) override {
    const Cell& cell = cells[c];
    const auto positions = probes.positions.subspan(cell.first_probe, cell.probe_count);
    index[c].build(positions, cell.first_probe);
    if (probes_in_place) {
      touch_pages(std::as_bytes(positions));
      touch_pages(std::as_bytes(probes.sh.subspan(cell.first_probe, cell.probe_count)));
    }
    if (occlusion_in_place && !probes.occlusion.empty()) {
      touch_pages(std::as_bytes(probes.occlusion.subspan(cell.first_probe, cell.probe_count)));
    }
    if (meshes_in_place && !meshes.empty()) touch_pages(std::as_bytes(meshes.subspan(cell.first_mesh, cell.mesh_count)));
    if (vertices_in_place && !vertices.empty()) {
      touch_pages(std::as_bytes(vertices.subspan(cell.first_vertex, cell.vertex_count)));
    }
    return {};
  }
  void unload(std::uint32_t c) override { index[c].clear(); }

  static int part_of(format::SectionType type) {
    switch (type) {
      case format::SectionType::kProbeLayout:
      case format::SectionType::kProbeSh:
        return Residency::kProbes;
      case format::SectionType::kProbeOcclusion:
        return Residency::kOcclusion;
      case format::SectionType::kMeshTable:
      case format::SectionType::kVertexLuminance:
        return Residency::kVertexLighting;
      default:
        return Residency::kOther;
    }
  }

  Result<void> parse(const WorldOptions& options) {
    const std::uint64_t atlas_bytes = VolumeAtlas::bytes_for(options.atlas_blocks);
    if (atlas_bytes > options.budget_bytes) {
      return Error{Errc::kOverBudget, name + ": the atlas (" + std::to_string(atlas_bytes) +
                                          " bytes) alone exceeds the budget of " + std::to_string(options.budget_bytes)};
    }
    const std::uint64_t left = options.budget_bytes - atlas_bytes;
    // zstd sections are decoded into pool memory: the budget must hold them before any is decoded.
    format::LightingViewOptions vo;
    vo.verify_hashes = false;
    vo.authoring = false;
    vo.max_decoded_bytes = left;
    const std::uint64_t to_decode = format::lighting_decoded_size(*container, vo);
    if (to_decode > left) {
      return Error{Errc::kOverBudget, name + ": decoding its zstd sections needs " + std::to_string(to_decode) +
                                          " bytes of pool memory, over the " + std::to_string(left) +
                                          " bytes the budget leaves beside the atlas"};
    }
    // One reader of the lighting sections, the one validate and read_bake use: every consistency
    // rule of spec/container.md 5.2 holds below, so spans are indexed by their record counts.
    // Hashes are not read (that would read the whole level); the records are mapped in place.
    auto v = format::view_lighting(*container, vo);
    if (!v) return bad(name, format::to_string(v.error()));
    view.emplace(std::move(*v));
    const format::LightingView& lv = *view;
    if (!lv.has_probe_layout) return bad(name, "no probe_layout section (the runtime lights from probes)");
    layout = lv.layout;
    const std::uint64_t n = lv.probes.size();
    if (n >= (std::uint64_t{1} << 30)) return bad(name, "probe_count " + std::to_string(n) + " is over the runtime's 2^30");
    probes.positions = lv.probes;
    probes.sh = lv.probe_sh;
    probes.occlusion = lv.occlusion;
    probes.occlusion_max_distance = layout.occlusion_max_distance;
    meshes = lv.meshes;
    vertices = lv.vertices;
    using T = format::SectionType;
    layout_in_place = lv.in_place(T::kProbeLayout);
    sh_in_place = lv.in_place(T::kProbeSh);
    probes_in_place = layout_in_place && sh_in_place;
    occlusion_in_place = lv.in_place(T::kProbeOcclusion);
    meshes_in_place = lv.in_place(T::kMeshTable);
    vertices_in_place = lv.in_place(T::kVertexLuminance);
    for (T t : {T::kProbeLayout, T::kProbeSh, T::kProbeOcclusion, T::kMeshTable, T::kVertexLuminance, T::kStreamingIndex,
                T::kMetadata, T::kAuthoringProbeSh, T::kAuthoringOcclusion, T::kAuthoringVertex, T::kMeshLighting}) {
      residency.fixed[part_of(t)] += lv.decoded_bytes(t);
    }

    if (lv.cells.empty()) {
      Cell all;
      all.probe_count = static_cast<std::uint32_t>(n);
      all.mesh_count = static_cast<std::uint32_t>(meshes.size());
      all.vertex_count = vertices.size();
      cells.push_back(all);
    } else {
      for (const format::StreamingCell& sc : lv.cells) {
        cells.push_back(Cell{sc.first_probe, sc.probe_count, sc.first_mesh, sc.mesh_count, sc.first_vertex, sc.vertex_count,
                             glm::vec3(0.0f), glm::vec3(0.0f)});
      }
    }
    // Query bounds from the probes themselves (declared bounds are not trusted for pruning).
    std::vector<CellFootprint> fp(cells.size());
    residency.cells.assign(cells.size(), {});
    residency.fixed[Residency::kAtlas] = atlas_bytes;
    // Mapped bytes every query reads: the layout header and the streaming index (in place).
    if (layout_in_place) residency.fixed[Residency::kProbes] += sizeof(format::ProbeLayoutHeader);
    if (const format::SectionInfo* si = container->find(format::SectionType::kStreamingIndex);
        si && si->compression == format::Compression::kNone)
      residency.fixed[Residency::kOther] += si->decoded_size;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      Cell& c = cells[i];
      glm::vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
      for (std::uint32_t k = 0; k < c.probe_count; ++k) {
        const auto& pp = probes.positions[c.first_probe + k].position;
        const glm::vec3 p(pp[0], pp[1], pp[2]);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
      if (lo.x > hi.x) lo = hi = glm::vec3(0.0f);  // no usable probe: a point box, never pruned wrongly
      c.lo = lo;
      c.hi = hi;
      Residency::Cell& rc = residency.cells[i];
      rc.bytes[Residency::kProbes] = ProbeIndex::bytes_for(c.probe_count);
      if (layout_in_place) rc.bytes[Residency::kProbes] += std::uint64_t{c.probe_count} * sizeof(format::ProbePosition);
      if (sh_in_place) rc.bytes[Residency::kProbes] += std::uint64_t{c.probe_count} * sizeof(codec::ProbeShRecord);
      if (occlusion_in_place && !probes.occlusion.empty())
        rc.bytes[Residency::kOcclusion] = std::uint64_t{c.probe_count} * sizeof(codec::OcclusionRecord);
      if (meshes_in_place) rc.bytes[Residency::kVertexLighting] += std::uint64_t{c.mesh_count} * sizeof(format::MeshEntry);
      if (vertices_in_place) rc.bytes[Residency::kVertexLighting] += c.vertex_count * sizeof(codec::VertexLuminanceRecord);
      if (Residency::total(rc.bytes) == 0) rc.bytes[Residency::kOther] = 1;
      rc.bounds_min = lo;
      rc.bounds_max = hi;
      fp[i] = CellFootprint{Residency::total(rc.bytes), lo, hi};
    }
    index.resize(cells.size());
    atlas.emplace(options.atlas_blocks);
    StreamingOptions so;
    so.budget_bytes = options.budget_bytes;
    so.fixed_bytes = Residency::total(residency.fixed);
    so.worker_thread = options.worker_thread;
    auto p = StreamingPool::create(std::move(fp), *this, so);
    if (!p) return Error{p.error().code, name + ": " + p.error().message};
    pool = std::move(*p);
    return {};
  }

  void refresh() { resident = pool->resident_cells(); }
};


World::World(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
World::~World() = default;

Result<std::unique_ptr<World>> World::open(const std::string& path, const WorldOptions& options) {
  auto c = format::Container::open(path);
  if (!c) return Error{Errc::kBadContainer, path + ": " + format::to_string(c.error())};
  auto impl = std::make_unique<Impl>();
  impl->name = path;
  impl->container.emplace(std::move(*c));
  auto r = impl->parse(options);
  if (!r) return r.error();
  return std::unique_ptr<World>(new World(std::move(impl)));
}

Result<std::unique_ptr<World>> World::from_memory(std::span<const std::byte> bytes, const WorldOptions& options) {
  auto c = format::Container::from_memory(bytes);
  if (!c) return Error{Errc::kBadContainer, "<memory>: " + format::to_string(c.error())};
  auto impl = std::make_unique<Impl>();
  impl->name = "<memory>";
  impl->container.emplace(std::move(*c));
  auto r = impl->parse(options);
  if (!r) return r.error();
  return std::unique_ptr<World>(new World(std::move(impl)));
}

void World::update(const glm::vec3& camera, float radius) {
  impl_->pool->update(camera, radius);
  impl_->refresh();
}
void World::update_all() {
  impl_->pool->update_all();
  impl_->refresh();
}
void World::poll() {
  impl_->pool->poll();
  impl_->refresh();
}
void World::wait_idle() {
  impl_->pool->wait_idle();
  impl_->refresh();
}
StreamingPool& World::streaming() { return *impl_->pool; }
const StreamingPool& World::streaming() const { return *impl_->pool; }
const Residency& World::residency() const { return impl_->residency; }
std::size_t World::cell_count() const { return impl_->cells.size(); }
std::size_t World::probe_count() const { return impl_->probes.positions.size(); }
const format::ProbeLayoutHeader& World::layout() const { return impl_->layout; }
ProbeData World::probes() const { return impl_->probes; }

void World::nearest_probes(const glm::vec3& p, NeighborList& out) const {
  // The cell holding p first (it usually fills the list), then neighbours that can still beat it.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::uint32_t c : impl_->resident) {
      const auto& cell = impl_->cells[c];
      const float d = distance_to_box(p, cell.lo, cell.hi);
      if ((pass == 0) != (d == 0.0f)) continue;
      if (d * d > out.bound2()) continue;
      impl_->index[c].query(p, out);
    }
  }
}

Result<ProbeSample> World::sample(const glm::vec3& point, const glm::vec3& orientation,
                                  const WeightOptions& options) const {
  NeighborList near(kProbeQueryCount);
  nearest_probes(point, near);
  if (near.size() == 0) return Error{Errc::kNotResident, "no resident probe near the sample point"};
  ProbeSample s;
  s.weights = probe_weights(impl_->probes, near.items(), point, orientation, options);
  s.radiance = blend_probes(impl_->probes, s.weights);
  return s;
}

Result<glm::vec3> World::irradiance(const glm::vec3& point, const glm::vec3& n, const WeightOptions& options) const {
  auto s = sample(point, n, options);
  if (!s) return s.error();
  return runtime::irradiance(s->radiance, n);
}

Result<ObjectId> World::add_object(const Obb& box) { return impl_->atlas->add_object(box); }
Result<void> World::set_object_box(ObjectId id, const Obb& box) { return impl_->atlas->set_box(id, box); }
Result<void> World::remove_object(ObjectId id) { return impl_->atlas->remove_object(id); }
std::size_t World::update_objects(const WeightOptions& options) {
  return impl_->atlas->update([&](const glm::vec3& corner, const glm::vec3& outward, codec::Sh3Rgb& out) {
    auto s = sample(corner, outward, options);
    if (!s) return false;
    out = s->radiance;
    return true;
  });
}
const VolumeAtlas& World::atlas() const { return *impl_->atlas; }

}  // namespace overcast::runtime
