#include "overcast/runtime/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include <glm/common.hpp>

#include "overcast/format/container.hpp"
#include "overcast/format/lighting.hpp"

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
  std::vector<std::vector<std::byte>> decoded;  // zstd sections, pool memory (fixed bytes)
  std::uint64_t decoded_bytes = 0;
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

  // The section's decoded bytes: in place when uncompressed, else decoded into pool memory after
  // checking the budget can hold it. Empty span when absent.
  Result<std::span<const std::byte>> section(format::SectionType type, std::uint64_t budget_left, bool& in_place) {
    in_place = true;
    const format::SectionInfo* s = container->find(type);
    if (!s) return std::span<const std::byte>{};
    const std::string sname = format::section_type_name(static_cast<std::uint32_t>(type));
    if (s->compression == format::Compression::kNone) {
      auto v = container->view(*s);
      if (!v) return bad(name, "section '" + sname + "': " + format::to_string(v.error()));
      return *v;
    }
    in_place = false;
    if (s->decoded_size > budget_left - decoded_bytes || budget_left < decoded_bytes) {
      return Error{Errc::kOverBudget, name + ": decoding section '" + sname + "' needs " +
                                          std::to_string(s->decoded_size) + " bytes of pool memory, over the budget"};
    }
    auto r = container->decode(*s);  // grows with the frame's output, not its declared size
    if (!r) return bad(name, "section '" + sname + "': " + format::to_string(r.error()));
    decoded_bytes += r->size();
    residency.fixed[part_of(type)] += r->size();
    decoded.push_back(std::move(r.value()));
    return std::span<const std::byte>(decoded.back());
  }

  // The runtime indexes every section by its record count, so the table entry and the payload
  // must agree before anything is read: the spec's record_size, and exactly a `header`-byte
  // header plus record_count records (compared by division: a wrapped record_count cannot match).
  Result<void> check_records(format::SectionType type, std::span<const std::byte> payload, std::uint32_t record_size,
                             std::uint64_t header) const {
    const format::SectionInfo* s = container->find(type);
    if (!s) return {};
    const std::string sname = format::section_type_name(static_cast<std::uint32_t>(type));
    if (s->record_size != record_size) {
      return bad(name, "section '" + sname + "': record_size " + std::to_string(s->record_size) + " should be " +
                           std::to_string(record_size));
    }
    const std::uint64_t size = payload.size();
    if (size < header || (size - header) % record_size != 0 || (size - header) / record_size != s->record_count) {
      return bad(name, "section '" + sname + "': " + std::to_string(size) + " bytes do not hold a " +
                           std::to_string(header) + "-byte header and record_count = " +
                           std::to_string(s->record_count) + " records of " + std::to_string(record_size) + " bytes");
    }
    return {};
  }

  // The parameters of the probe layout (spec/container.md 5.2 rule 4), cheap to check at open.
  Result<void> check_layout(std::uint64_t record_count) const {
    const auto finite3 = [](const float v[3]) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); };
    const std::uint64_t n = layout.probe_count;
    if (n != record_count) {
      return bad(name, "probe_layout: probe_count " + std::to_string(n) + " != record_count " + std::to_string(record_count));
    }
    if (layout.kind == static_cast<std::uint32_t>(format::ProbeLayoutKind::kGrid)) {
      const std::uint64_t xy = std::uint64_t{layout.dims[0]} * layout.dims[1];
      if ((layout.dims[2] != 0 && xy > UINT64_MAX / layout.dims[2]) || xy * layout.dims[2] != n) {
        return bad(name, "probe_layout: grid dims " + std::to_string(layout.dims[0]) + "x" + std::to_string(layout.dims[1]) +
                             "x" + std::to_string(layout.dims[2]) + " do not make " + std::to_string(n) + " probes");
      }
      if (!finite3(layout.spacing) || !(layout.spacing[0] > 0 && layout.spacing[1] > 0 && layout.spacing[2] > 0)) {
        return bad(name, "probe_layout: grid spacing must be finite and > 0");
      }
      if (!finite3(layout.origin)) return bad(name, "probe_layout: grid origin is not finite");
    } else if (layout.kind != static_cast<std::uint32_t>(format::ProbeLayoutKind::kExplicit)) {
      return bad(name, "probe_layout: unknown layout kind " + std::to_string(layout.kind));
    }
    if (!std::isfinite(layout.occlusion_max_distance) || layout.occlusion_max_distance < 0) {
      return bad(name, "probe_layout: occlusion_max_distance must be finite and >= 0");
    }
    return {};
  }

  Result<void> parse(const WorldOptions& options) {
    const std::uint64_t atlas_bytes = VolumeAtlas::bytes_for(options.atlas_blocks);
    if (atlas_bytes > options.budget_bytes) {
      return Error{Errc::kOverBudget, name + ": the atlas (" + std::to_string(atlas_bytes) +
                                          " bytes) alone exceeds the budget of " + std::to_string(options.budget_bytes)};
    }
    const std::uint64_t left = options.budget_bytes - atlas_bytes;
    decoded.reserve(8);  // spans into decoded[] must stay valid
    bool in_place = true;
    auto lb = section(format::SectionType::kProbeLayout, left, probes_in_place);
    if (!lb) return lb.error();
    if (lb->size() < sizeof(format::ProbeLayoutHeader)) return bad(name, "probe_layout section missing or truncated");
    if (auto r = check_records(format::SectionType::kProbeLayout, *lb, sizeof(format::ProbePosition), sizeof layout); !r) {
      return r;
    }
    std::memcpy(&layout, lb->data(), sizeof layout);
    const std::uint64_t n = layout.probe_count;
    if (n >= (std::uint64_t{1} << 30)) return bad(name, "probe_count " + std::to_string(n) + " is over the runtime's 2^30");
    if (auto r = check_layout(container->find(format::SectionType::kProbeLayout)->record_count); !r) return r;
    probes.positions = {reinterpret_cast<const format::ProbePosition*>(lb->data() + sizeof layout), n};
    probes.occlusion_max_distance = layout.occlusion_max_distance;
    layout_in_place = probes_in_place;
    auto sb = section(format::SectionType::kProbeSh, left, in_place);
    if (!sb) return sb.error();
    sh_in_place = in_place;
    probes_in_place = probes_in_place && in_place;
    if (auto r = check_records(format::SectionType::kProbeSh, *sb, sizeof(codec::ProbeShRecord), 0); !r) return r;
    if (sb->size() != n * sizeof(codec::ProbeShRecord)) {
      return bad(name, "probe_sh holds " + std::to_string(sb->size() / sizeof(codec::ProbeShRecord)) + " records for " +
                           std::to_string(n) + " probes");
    }
    probes.sh = {reinterpret_cast<const codec::ProbeShRecord*>(sb->data()), n};
    auto ob = section(format::SectionType::kProbeOcclusion, left, occlusion_in_place);
    if (!ob) return ob.error();
    if (!ob->empty() || container->find(format::SectionType::kProbeOcclusion)) {
      if (auto r = check_records(format::SectionType::kProbeOcclusion, *ob, sizeof(codec::OcclusionRecord), 0); !r) return r;
      if (ob->size() != n * sizeof(codec::OcclusionRecord)) {
        return bad(name, "probe_occlusion holds " + std::to_string(ob->size() / sizeof(codec::OcclusionRecord)) +
                             " records for " + std::to_string(n) + " probes");
      }
      probes.occlusion = {reinterpret_cast<const codec::OcclusionRecord*>(ob->data()), n};
      if (n == 0) probes.occlusion = {};
    }
    auto mb = section(format::SectionType::kMeshTable, left, meshes_in_place);
    if (!mb) return mb.error();
    if (auto r = check_records(format::SectionType::kMeshTable, *mb, sizeof(format::MeshEntry), 0); !r) return r;
    meshes = {reinterpret_cast<const format::MeshEntry*>(mb->data()), mb->size() / sizeof(format::MeshEntry)};
    auto vb = section(format::SectionType::kVertexLuminance, left, vertices_in_place);
    if (!vb) return vb.error();
    if (auto r = check_records(format::SectionType::kVertexLuminance, *vb, sizeof(codec::VertexLuminanceRecord), 0); !r) {
      return r;
    }
    vertices = {reinterpret_cast<const codec::VertexLuminanceRecord*>(vb->data()), vb->size() / 4};
    // Each mesh's stream must lie inside vertex_luminance (a renderer indexes it per mesh).
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      format::MeshEntry m;
      std::memcpy(&m, &meshes[i], sizeof m);
      if (m.first_vertex > vertices.size() || m.vertex_count > vertices.size() - m.first_vertex) {
        return bad(name, "mesh " + std::to_string(i) + " has vertices [" + std::to_string(m.first_vertex) + ", +" +
                             std::to_string(m.vertex_count) + ") but vertex_luminance holds " +
                             std::to_string(vertices.size()));
      }
    }

    auto cb = section(format::SectionType::kStreamingIndex, left, in_place);
    if (!cb) return cb.error();
    std::uint64_t cell_count = 0;
    if (auto r = check_records(format::SectionType::kStreamingIndex, *cb, sizeof(format::StreamingCell),
                               sizeof(format::StreamingIndexHeader));
        !r) {
      return r;
    }
    if (cb->size() >= sizeof(format::StreamingIndexHeader)) {
      format::StreamingIndexHeader h;
      std::memcpy(&h, cb->data(), sizeof h);
      cell_count = h.cell_count;
      if (!std::isfinite(h.cell_size) || !(h.cell_size > 0)) {
        return bad(name, "streaming_index: cell_size must be finite and > 0");
      }
      if (!std::isfinite(h.origin[0]) || !std::isfinite(h.origin[1]) || !std::isfinite(h.origin[2])) {
        return bad(name, "streaming_index: origin is not finite");
      }
      if (cell_count != container->find(format::SectionType::kStreamingIndex)->record_count) {
        return bad(name, "streaming_index: cell_count " + std::to_string(cell_count) + " != record_count " +
                             std::to_string(container->find(format::SectionType::kStreamingIndex)->record_count));
      }
    }
    if (cell_count == 0) {
      Cell all;
      all.probe_count = static_cast<std::uint32_t>(n);
      all.mesh_count = static_cast<std::uint32_t>(meshes.size());
      all.vertex_count = vertices.size();
      cells.push_back(all);
    } else {
      for (std::uint64_t i = 0; i < cell_count; ++i) {
        format::StreamingCell sc;
        std::memcpy(&sc, cb->data() + sizeof(format::StreamingIndexHeader) + i * sizeof sc, sizeof sc);
        if (std::uint64_t{sc.first_probe} + sc.probe_count > n ||
            std::uint64_t{sc.first_mesh} + sc.mesh_count > meshes.size() ||
            sc.first_vertex > vertices.size() || sc.vertex_count > vertices.size() - sc.first_vertex) {
          return bad(name, "streaming cell " + std::to_string(i) + " reaches past the end of its sections");
        }
        Cell c;
        c.first_probe = sc.first_probe;
        c.probe_count = sc.probe_count;
        c.first_mesh = sc.first_mesh;
        c.mesh_count = sc.mesh_count;
        c.first_vertex = sc.first_vertex;
        c.vertex_count = sc.vertex_count;
        cells.push_back(c);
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
