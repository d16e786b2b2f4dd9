#include <overcast/runtime/world.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <mutex>
#include <numeric>
#include <optional>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <overcast/codec/probe_record.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/runtime/surroundings.hpp>

namespace overcast::runtime {

namespace {
constexpr std::uint64_t kPage = 4096;
constexpr std::size_t kShFloats = 27;  // an SH3 RGB as floats
static_assert(kShFloats == std::tuple_size_v<decltype(codec::Sh3Rgb::c)> * 3);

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
// The box of a run of probe positions (a point at 0 for none), or the index in the run of the
// first position that is not finite.
struct ProbeBox {
  glm::vec3 lo{0.0f}, hi{0.0f};
  std::optional<std::size_t> not_finite;
};
ProbeBox probe_box(std::span<const format::ProbePosition> positions) {
  ProbeBox b;
  if (positions.empty()) return b;
  b.lo = glm::vec3(std::numeric_limits<float>::infinity());
  b.hi = glm::vec3(-std::numeric_limits<float>::infinity());
  for (std::size_t k = 0; k < positions.size(); ++k) {
    const auto& pp = positions[k].position;
    const glm::vec3 q(pp[0], pp[1], pp[2]);
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) {
      b.not_finite = k;
      return b;
    }
    b.lo = glm::min(b.lo, q);
    b.hi = glm::max(b.hi, q);
  }
  return b;
}
}  // namespace

struct World::Impl final : CellLoader, CellCatalog {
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

  // The streaming index is read where it lies (the mapping, or the view's decoded copy) each time
  // a cell is asked for: nothing is held per cell of the level. Without one, one cell holds
  // everything, bounded by its probes.
  struct Cell {
    std::uint32_t first_probe = 0, probe_count = 0, first_mesh = 0, mesh_count = 0;
    std::uint64_t first_vertex = 0, vertex_count = 0;
  };
  std::span<const format::StreamingCell> index;  // empty: no streaming index
  bool index_in_place = false;
  format::StreamingIndexHeader streaming;
  Cell whole;
  glm::vec3 whole_lo{0.0f}, whole_hi{0.0f};
  // Lookup by coordinates: the cells in (z, y, x) order (`order` maps a sorted position to its
  // cell; empty when the file's order is already sorted, as every overcast writer's is), and one
  // row per distinct (z, y): its range of sorted positions. Counted as fixed bytes.
  std::vector<std::uint32_t> order;
  struct Row {
    std::int32_t z = 0, y = 0;
    std::uint32_t begin = 0, end = 0;
  };
  std::vector<Row> rows;
  std::array<std::int32_t, 3> coord_min{0, 0, 0}, coord_max{0, 0, 0};
  double slack = 0;  // cells: the largest format::cell_box_slack of the file

  // A resident cell's data, built by load() on the worker and handed over on the engine thread.
  struct Loaded {
    ProbeIndex index;
    glm::vec3 lo{0.0f}, hi{0.0f};  // of the cell's probes (what queries prune with)
    // The sum of its valid probes' decoded SH (binary64, probe order) and their count: the
    // fallback radiance is the mean over the resident cells.
    std::array<double, kShFloats> sh_sum{};
    std::uint64_t valid = 0;
  };
  std::mutex staged_mu;
  std::unordered_map<std::uint32_t, std::unique_ptr<Loaded>> staged;  // under staged_mu
  std::unordered_map<std::uint32_t, std::unique_ptr<Loaded>> loaded;  // engine thread
  // Engine thread: the resident cells, ascending, and each one's data (resident[i] is
  // resident_ids[i]'s); previous_ids holds the last refresh's list, to see a change without a copy.
  std::vector<std::uint32_t> resident_ids, previous_ids;
  std::vector<const Loaded*> resident;
  codec::Sh3Rgb fallback{};
  bool has_fallback = false;
  std::uint32_t mesh_version = 0;  // the vertex luminance record_version
  std::span<const format::MeshLighting> mesh_lighting;
  std::optional<VolumeAtlas> atlas;
  std::unique_ptr<StreamingPool> pool;  // last: destroyed first, while the loader's data lives

  ~Impl() override { pool.reset(); }

  Cell cell_at(std::uint32_t c) const {
    if (index.empty()) return whole;
    const format::StreamingCell& sc = index[c];
    return Cell{sc.first_probe, sc.probe_count, sc.first_mesh, sc.mesh_count, sc.first_vertex, sc.vertex_count};
  }
  const format::StreamingCell& sorted_cell(std::uint32_t k) const { return index[order.empty() ? k : order[k]]; }
  std::uint32_t sorted_id(std::uint32_t k) const { return order.empty() ? k : order[k]; }

  static float to_float(double v) {
    return static_cast<float>(std::clamp(v, -static_cast<double>(std::numeric_limits<float>::max()),
                                         static_cast<double>(std::numeric_limits<float>::max())));
  }

  // The box the pool streams cell c by: its coordinate box (format::cell_box), cut down to the
  // declared bounds of its probes and meshes when it holds any. Its probes lie in both (checked
  // at open; load() checks again before it indexes them).
  void box_of(std::uint32_t c, glm::vec3& lo, glm::vec3& hi) const {
    if (index.empty()) {
      lo = whole_lo;
      hi = whole_hi;
      return;
    }
    const format::StreamingCell& sc = index[c];
    double box_lo[3], box_hi[3];
    format::cell_box(streaming, sc, box_lo, box_hi);
    for (int a = 0; a < 3; ++a) {
      double l = box_lo[a], h = box_hi[a];
      if (sc.probe_count + sc.mesh_count > 0) {  // declared bounds: finite, min <= max (checked at open)
        const auto dl = static_cast<double>(sc.bounds_min[a]), dh = static_cast<double>(sc.bounds_max[a]);
        const double nl = std::max(l, dl), nh = std::min(h, dh);
        if (nl <= nh) {
          l = nl;
          h = nh;
        } else {  // they do not meet: a point of the coordinate box (a cell with probes fails its load)
          l = h = std::clamp(dl, l, h);
        }
      }
      lo[a] = to_float(l);
      hi[a] = to_float(h);
    }
  }

  Residency::Cell cell_residency(std::uint32_t c) const {
    const Cell cell = cell_at(c);
    Residency::Cell rc;
    rc.bytes[Residency::kProbes] = ProbeIndex::bytes_for(cell.probe_count);
    if (layout_in_place) rc.bytes[Residency::kProbes] += std::uint64_t{cell.probe_count} * sizeof(format::ProbePosition);
    if (sh_in_place) rc.bytes[Residency::kProbes] += std::uint64_t{cell.probe_count} * sizeof(codec::ProbeShRecord);
    if (occlusion_in_place && !probes.occlusion.empty())
      rc.bytes[Residency::kOcclusion] = std::uint64_t{cell.probe_count} * sizeof(codec::OcclusionRecord);
    if (meshes_in_place) rc.bytes[Residency::kVertexLighting] += std::uint64_t{cell.mesh_count} * sizeof(format::MeshEntry);
    if (vertices_in_place) rc.bytes[Residency::kVertexLighting] += cell.vertex_count * sizeof(codec::VertexLuminanceRecord);
    if (index_in_place) rc.bytes[Residency::kOther] += sizeof(format::StreamingCell);  // its entry, read in place
    if (Residency::total(rc.bytes) == 0) rc.bytes[Residency::kOther] = 1;
    box_of(c, rc.bounds_min, rc.bounds_max);
    return rc;
  }

  // CellCatalog.
  std::uint32_t cell_count() const override { return index.empty() ? 1u : static_cast<std::uint32_t>(index.size()); }
  CellFootprint footprint(std::uint32_t c) const override {
    const Residency::Cell rc = cell_residency(c);
    return CellFootprint{Residency::total(rc.bytes), rc.bounds_min, rc.bounds_max};
  }
  void cells_near(const glm::vec3& p, float radius, std::vector<std::uint32_t>& out) override {
    if (index.empty()) {
      out.push_back(0);
      return;
    }
    // The coordinates whose boxes can reach the query box (a little larger than the sphere, so
    // what float rounding in distance_to_box may still call within `radius` is offered).
    std::array<std::int64_t, 3> c0{}, c1{};
    const auto size = static_cast<double>(streaming.cell_size);
    for (std::size_t a = 0; a < 3; ++a) {
      const double c = static_cast<double>(p[static_cast<int>(a)]), r = static_cast<double>(radius);
      const double margin = 1e-5 * (std::abs(c) + r) + 1e-5;
      const double u0 = (c - r - margin - static_cast<double>(streaming.origin[a])) / size - slack;
      const double u1 = (c + r + margin - static_cast<double>(streaming.origin[a])) / size + slack;
      c0[a] = static_cast<std::int64_t>(std::max(std::floor(u0), static_cast<double>(coord_min[a])));
      c1[a] = static_cast<std::int64_t>(std::min(std::floor(u1), static_cast<double>(coord_max[a])));
      if (c0[a] > c1[a]) return;
    }
    // The rows of the query's (z, y) range, visited by jumping between them (lower_bound), so a
    // sparse file with far-apart coordinates costs the rows it has, not the integers between.
    using Key = std::pair<std::int64_t, std::int64_t>;
    const auto from = [&](std::vector<Row>::const_iterator at, Key k) {
      return std::lower_bound(at, rows.cend(), k, [](const Row& r, const Key& key) { return Key(r.z, r.y) < key; });
    };
    for (auto row = from(rows.cbegin(), Key(c0[2], c0[1])); row != rows.cend() && row->z <= c1[2];) {
      if (row->y < c0[1]) {
        row = from(row, Key(row->z, c0[1]));
        continue;
      }
      if (row->y > c1[1]) {
        row = from(row, Key(std::int64_t{row->z} + 1, c0[1]));
        continue;
      }
      std::uint32_t lo = row->begin, hi = row->end;  // first sorted position with x >= c0.x
      while (lo < hi) {
        const std::uint32_t mid = lo + (hi - lo) / 2;
        if (sorted_cell(mid).coord[0] < c0[0]) {
          lo = mid + 1;
        } else {
          hi = mid;
        }
      }
      for (std::uint32_t k = lo; k < row->end && sorted_cell(k).coord[0] <= c1[0]; ++k) out.push_back(sorted_id(k));
      ++row;
    }
  }

  // CellLoader.
  Result<void> load(std::uint32_t c) override {
    const Cell cell = cell_at(c);
    const auto positions = probes.positions.subspan(cell.first_probe, cell.probe_count);
    auto data = std::make_unique<Loaded>();
    // What open left to the load (rules 4 and 7 of spec/container.md 5.2 for this cell's probes):
    // every position finite, and inside the cell's box (its declared bounds and its coordinate
    // box). A cell that breaks them fails to load and is never used.
    const ProbeBox pb = probe_box(positions);  // no probe: a point box, never pruned wrongly
    if (pb.not_finite) {
      return bad(name, "probe " + std::to_string(cell.first_probe + *pb.not_finite) + " position is not finite");
    }
    if (!index.empty() && cell.probe_count > 0) {
      glm::vec3 blo, bhi;
      box_of(c, blo, bhi);
      if (glm::any(glm::lessThan(pb.lo, blo)) || glm::any(glm::greaterThan(pb.hi, bhi))) {
        return bad(name, "streaming cell " + std::to_string(c) +
                             " holds a probe outside its bounds or its coordinate box (spec/container.md 5.2 rule 7)");
      }
    }
    data->lo = pb.lo;
    data->hi = pb.hi;
    for (std::uint32_t k = 0; k < cell.probe_count; ++k) {
      if ((positions[k].flags & format::kProbeValid) == 0) continue;
      const codec::Sh3Rgb sh = codec::decode_probe_sh(probes.sh[cell.first_probe + k]);
      std::size_t f = 0;  // coefficient i's channel ch at 3 i + ch
      for (const glm::vec3& coefficient : sh.c)
        for (int ch = 0; ch < 3; ++ch) data->sh_sum[f++] += static_cast<double>(coefficient[ch]);
      ++data->valid;
    }
    data->index.build(positions, cell.first_probe);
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
    std::lock_guard<std::mutex> lock(staged_mu);
    staged[c] = std::move(data);
    return {};
  }
  void unload(std::uint32_t c) override {
    loaded.erase(c);
    std::lock_guard<std::mutex> lock(staged_mu);
    staged.erase(c);
  }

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

  // The lookup by coordinates, from one pass over the index (a sort only when the file's cells
  // are not in (z, y, x) order).
  void build_lookup() {
    const auto key = [](const format::StreamingCell& c) { return std::make_tuple(c.coord[2], c.coord[1], c.coord[0]); };
    bool sorted = true;
    for (std::size_t i = 0; i < index.size(); ++i) {
      if (i > 0 && !(key(index[i - 1]) < key(index[i]))) sorted = false;
      for (std::size_t a = 0; a < 3; ++a) {
        const std::int32_t v = index[i].coord[a];
        coord_min[a] = i == 0 ? v : std::min(coord_min[a], v);
        coord_max[a] = i == 0 ? v : std::max(coord_max[a], v);
      }
      slack = std::max(slack, format::cell_box_slack(streaming, index[i]));
    }
    if (!sorted) {
      order.resize(index.size());
      std::iota(order.begin(), order.end(), 0u);
      std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key(index[a]) < key(index[b]); });
    }
    for (std::uint32_t k = 0; k < index.size(); ++k) {
      const format::StreamingCell& c = sorted_cell(k);
      if (rows.empty() || rows.back().z != c.coord[2] || rows.back().y != c.coord[1]) {
        rows.push_back(Row{c.coord[2], c.coord[1], k, k});
      }
      rows.back().end = k + 1;
    }
    rows.shrink_to_fit();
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
    vo.probe_positions = false;  // a cell's probes are checked when it loads (load())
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
    probes.occlusion_model = codec::occlusion_model_of(lv.occlusion_record_version);
    meshes = lv.meshes;
    vertices = lv.vertices;
    mesh_version = lv.vertex_record_version;
    mesh_lighting = lv.mesh_lighting;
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
    residency.fixed[Residency::kAtlas] = atlas_bytes;
    // Mapped bytes every query reads: the layout header (in place).
    if (layout_in_place) residency.fixed[Residency::kProbes] += sizeof(format::ProbeLayoutHeader);

    if (lv.cells.empty()) {
      whole.probe_count = static_cast<std::uint32_t>(n);
      whole.mesh_count = static_cast<std::uint32_t>(meshes.size());
      whole.vertex_count = vertices.size();
      // Bounded by its probes (no index declares bounds): open reads them, and refuses what
      // validate refuses (rule 4, left out of the view's checks above).
      const ProbeBox pb = probe_box(probes.positions);
      if (pb.not_finite) {
        return bad(name, "probe_layout: probe " + std::to_string(*pb.not_finite) + " position is not finite");
      }
      whole_lo = pb.lo;
      whole_hi = pb.hi;
    } else {
      index = lv.cells;
      streaming = lv.streaming;
      index_in_place = lv.in_place(T::kStreamingIndex);
      build_lookup();
      // The index header (in place) and the lookup: what every camera query reads.
      if (index_in_place) residency.fixed[Residency::kOther] += sizeof(format::StreamingIndexHeader);
      residency.fixed[Residency::kOther] += rows.capacity() * sizeof(Row) + order.capacity() * sizeof(std::uint32_t);
    }
    atlas.emplace(options.atlas_blocks);
    StreamingOptions so;
    so.budget_bytes = options.budget_bytes;
    so.fixed_bytes = Residency::total(residency.fixed);
    so.worker_thread = options.worker_thread;
    auto p = StreamingPool::create(static_cast<CellCatalog&>(*this), *this, so);
    if (!p) return Error{p.error().code, name + ": " + p.error().message};
    pool = std::move(*p);
    return {};
  }

  // After every pool call (engine thread): takes over the finished loads, lists the resident cells.
  void refresh() {
    {
      std::lock_guard<std::mutex> lock(staged_mu);
      for (auto& [c, data] : staged) loaded[c] = std::move(data);
      staged.clear();
    }
    previous_ids.swap(resident_ids);
    resident.clear();
    resident_ids.clear();
    for (std::uint32_t c : pool->resident_cells()) {
      auto it = loaded.find(c);
      if (it == loaded.end()) continue;
      resident.push_back(it->second.get());
      resident_ids.push_back(c);
    }
    if (resident_ids != previous_ids) update_fallback();
  }

  // The mean SH of the resident cells' valid probes; kept as it was when none holds one.
  void update_fallback() {
    std::array<double, kShFloats> sum{};
    std::uint64_t count = 0;
    for (const Loaded* r : resident) {
      for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += r->sh_sum[k];
      count += r->valid;
    }
    if (count == 0) return;
    std::size_t f = 0;
    for (glm::vec3& coefficient : fallback.c)
      for (int ch = 0; ch < 3; ++ch) coefficient[ch] = static_cast<float>(sum[f++] / static_cast<double>(count));
    has_fallback = true;
  }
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
Residency::Cell World::cell_residency(std::uint32_t cell) const { return impl_->cell_residency(cell); }
std::size_t World::cell_count() const { return impl_->cell_count(); }
std::size_t World::probe_count() const { return impl_->probes.positions.size(); }
const format::ProbeLayoutHeader& World::layout() const { return impl_->layout; }
ProbeData World::probes() const { return impl_->probes; }

void World::nearest_probes(const glm::vec3& p, NeighborList& out) const {
  // The cell holding p first (it usually fills the list), then neighbours that can still beat it.
  for (int pass = 0; pass < 2; ++pass) {
    for (const Impl::Loaded* cell : impl_->resident) {
      const float d = distance_to_box(p, cell->lo, cell->hi);
      if ((pass == 0) != (d == 0.0f)) continue;
      if (d * d > out.bound2()) continue;
      cell->index.query(p, out);
    }
  }
}

Result<ProbeSample> World::sample(const glm::vec3& point, const glm::vec3& orientation,
                                  const WeightOptions& options) const {
  NeighborList near(kProbeQueryCount);
  nearest_probes(point, near);
  if (near.size() == 0) return Error{Errc::kNotResident, "no resident probe near the sample point"};
  ProbeSample s;
  s.weights = point_probe_weights(impl_->probes, near.items(), [&](NeighborList& wide) { nearest_probes(point, wide); },
                                  point, orientation, options);
  s.radiance = blend_probes(impl_->probes, s.weights);
  return s;
}

Result<glm::vec3> World::irradiance(const glm::vec3& point, const glm::vec3& n, const WeightOptions& options) const {
  auto s = sample(point, n, options);
  if (!s) return s.error();
  return runtime::irradiance(s->radiance, n);
}

float World::static_normal_bias() const { return runtime::static_normal_bias(impl_->layout); }

Result<ProbeSample> World::static_sample(const glm::vec3& p, const glm::vec3& n, const WeightOptions& options) const {
  // The renderer's lookup (spec/lighting.md 9): the plain blend the shader runs, tested farther out.
  const float bias = static_normal_bias();
  return sample(static_lookup_point(p, n, bias), n, static_lookup_options(p, n, bias, options));
}

Result<glm::vec3> World::static_irradiance(const glm::vec3& p, const glm::vec3& n, const WeightOptions& options) const {
  auto s = static_sample(p, n, options);
  if (!s) return s.error();
  return runtime::irradiance(s->radiance, n);
}

const codec::Sh3Rgb& World::fallback_radiance() const { return impl_->fallback; }
bool World::has_fallback() const { return impl_->has_fallback; }

Result<CellInfo> World::cell(std::uint32_t c) const {
  if (c >= impl_->cell_count()) {
    return Error{Errc::kInvalidArgument, impl_->name + ": cell " + std::to_string(c) + " of " +
                                             std::to_string(impl_->cell_count())};
  }
  const Impl::Cell cc = impl_->cell_at(c);
  CellInfo info;
  if (!impl_->index.empty()) {
    for (std::size_t a = 0; a < 3; ++a) info.coord[a] = impl_->index[c].coord[a];
  }
  info.first_probe = cc.first_probe;
  info.probe_count = cc.probe_count;
  info.first_mesh = cc.first_mesh;
  info.mesh_count = cc.mesh_count;
  info.first_vertex = cc.first_vertex;
  info.vertex_count = cc.vertex_count;
  info.resident = std::binary_search(impl_->resident_ids.begin(), impl_->resident_ids.end(), c);
  return info;
}

std::span<const std::uint32_t> World::resident_cells() const { return impl_->resident_ids; }
std::size_t World::mesh_count() const { return impl_->meshes.size(); }

Result<MeshInfo> World::mesh(std::uint32_t m) const {
  if (m >= impl_->meshes.size()) {
    return Error{Errc::kInvalidArgument, impl_->name + ": mesh " + std::to_string(m) + " of " +
                                             std::to_string(impl_->meshes.size())};
  }
  MeshInfo info;
  info.entry = impl_->meshes[m];
  info.lighting = m < impl_->mesh_lighting.size() ? impl_->mesh_lighting[m] : format::MeshLighting::kVertex;
  info.luminance_version = impl_->mesh_version;
  // view_lighting checked every stream's range (spec/container.md 5.2).
  info.vertices = impl_->vertices.subspan(info.entry.first_vertex, info.entry.vertex_count);
  // Without a streaming index the one cell holds every mesh, whatever its entry says.
  const std::uint32_t c = impl_->index.empty() ? 0u : info.entry.cell;
  info.resident = std::binary_search(impl_->resident_ids.begin(), impl_->resident_ids.end(), c);
  return info;
}

Result<ObjectId> World::add_object(const Obb& box) { return impl_->atlas->add_object(box); }
Result<void> World::set_object_box(ObjectId id, const Obb& box) { return impl_->atlas->set_box(id, box); }
Result<void> World::remove_object(ObjectId id) { return impl_->atlas->remove_object(id); }
std::size_t World::update_objects(const WeightOptions& options, bool object_shadow) {
  const float bias = static_normal_bias();
  return impl_->atlas->update([&](const glm::vec3& corner, const glm::vec3& outward, const Obb& box,
                                  codec::Sh3Rgb& out) {
    NeighborList near(kProbeQueryCount);
    nearest_probes(corner, near);
    if (near.size() == 0) {
      out = impl_->fallback;  // nothing resident answers: the resident cells' mean, never zero once seen
      return false;
    }
    out = corner_radiance(impl_->probes, near.items(), corner, outward, box, options, object_shadow, bias,
                          [&](NeighborList& wide) { nearest_probes(corner, wide); });
    return true;
  });
}
const VolumeAtlas& World::atlas() const { return *impl_->atlas; }
void World::take_changed_blocks(std::vector<std::uint32_t>& out) { impl_->atlas->take_changed_blocks(out); }

}  // namespace overcast::runtime
