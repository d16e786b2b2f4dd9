#include <overcast/render/residency.hpp>

#include <algorithm>
#include <iterator>
#include <cmath>
#include <string>
#include <utility>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/render/constants_shading.hpp>
#include "frame.hpp"

namespace overcast::render {

namespace {
constexpr std::uint32_t kMaxSlotProbes = 65536;
constexpr std::uint64_t kMaxPoolProbes = std::uint64_t{1} << 30;
}  // namespace

struct ProbeResidency::Pool {
  std::vector<format::ProbePosition> positions;
  std::vector<codec::ProbeShRecord> sh;
  std::vector<codec::OcclusionRecord> occlusion;  // empty when the file has none
};

GpuProbe pack_gpu_probe(const ProbeRecords& records, std::size_t i) {
  GpuProbe g{};
  for (int a = 0; a < 3; ++a) g.position[a] = records.positions[i].position[a];
  const codec::Sh3Rgb sh = codec::decode_probe_sh(records.sh[i]);
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) g.sh[3 * k + c] = sh.c[k][c];
  if (!records.occlusion.empty()) {
    const codec::OcclusionFit fit = codec::decode_occlusion(records.occlusion[i], records.occlusion_max_distance);
    for (int a = 0; a < 3; ++a) {
      g.primary[a] = fit.primary[a];
      g.secondary[a] = fit.secondary[a];
    }
    for (int d = 0; d < 6; ++d) g.depth[d] = fit.depth[d];
    g.depth[6] = static_cast<float>(records.occlusion_model);  // shade.comp: 2 reads the box
  }
  return g;
}

std::uint64_t gpu_atlas_bytes(std::size_t blocks) {
  const detail::AtlasExtent e = detail::atlas_extent(blocks);
  const std::uint64_t texels = std::uint64_t{e.width} * e.height * e.depth;
  return 2 * texels * 16 * kAtlasTextures;  // the textures, and their staging buffer
}

std::uint64_t ProbeResidency::slot_bytes(std::uint32_t slot_probes) { return std::uint64_t{slot_probes} * kGpuBytesPerProbe; }

namespace {
// The slots of `world`'s largest cell (at least one, so a pool exists) and of all its cells
// together (a pool of that many never waits), in one pass over the streaming index.
struct SlotTotals {
  std::uint64_t largest = 1, total = 0;
};
SlotTotals slot_totals(const runtime::World& world, std::uint32_t slot_probes) {
  SlotTotals t;
  for (std::uint32_t c = 0; c < world.cell_count(); ++c) {
    auto cell = world.cell(c);
    if (!cell) continue;
    const std::uint64_t slots = (std::uint64_t{cell->probe_count} + slot_probes - 1) / slot_probes;
    t.largest = std::max(t.largest, slots);
    t.total += slots;
  }
  return t;
}
}  // namespace

std::uint64_t ProbeResidency::fixed_gpu_bytes(const runtime::World& world, std::uint32_t slot_probes) {
  if (slot_probes == 0) return 0;
  return slot_totals(world, slot_probes).largest * slot_bytes(slot_probes);
}

namespace {
// The slots a budget at or above the fixed bytes buys (checked by the callers, which have the
// fixed bytes already: finding them reads every cell's index entry).
std::uint64_t slots_within(const runtime::World& world, std::uint64_t budget, std::uint32_t slot_probes) {
  const std::uint64_t slots = budget / ProbeResidency::slot_bytes(slot_probes);
  // Never more than the whole level needs: every cell wastes less than one slot.
  const std::uint64_t need = world.cell_count() + world.probe_count() / slot_probes + 1;
  return std::min({slots, need, kMaxPoolProbes / slot_probes});
}
}  // namespace

std::uint64_t ProbeResidency::pool_slots(const runtime::World& world, const ResidencyOptions& options) {
  if (options.slot_probes == 0 || options.slot_probes > kMaxSlotProbes) return 0;
  if (options.budget_bytes < fixed_gpu_bytes(world, options.slot_probes)) return 0;
  return slots_within(world, options.budget_bytes, options.slot_probes);
}

namespace {
// The records of `world`'s largest vertex-lit mesh and of all of them together, in one pass over
// the mesh table.
struct RecordTotals {
  std::uint64_t largest = 0, total = 0;
};
RecordTotals record_totals(const runtime::World& world);
}  // namespace

Result<GpuBudgetPlan> plan_gpu_budget(const runtime::World& world, std::uint64_t gpu_budget, std::uint32_t slot_probes,
                                      std::size_t atlas_blocks) {
  if (slot_probes == 0 || slot_probes > kMaxSlotProbes) {
    return Error{ErrorCode::kInvalidArgument, "slot_probes " + std::to_string(slot_probes) + " is not in 1..65536"};
  }
  GpuBudgetPlan p;
  p.budget_bytes = gpu_budget;
  p.slot_probes = slot_probes;
  p.slot_bytes = ProbeResidency::slot_bytes(slot_probes);
  p.atlas_bytes = gpu_atlas_bytes(atlas_blocks);
  const SlotTotals slots = slot_totals(world, slot_probes);
  const std::uint64_t cell = slots.largest * p.slot_bytes;  // ProbeResidency::fixed_gpu_bytes
  const RecordTotals records = record_totals(world);
  p.luminance_fixed_bytes = records.largest * LuminanceResidency::kRecordBytes;
  p.luminance_level_bytes = records.total * LuminanceResidency::kRecordBytes;
  p.fixed_bytes = p.atlas_bytes + cell + p.luminance_fixed_bytes;
  if (gpu_budget < p.fixed_bytes) {
    return Error{ErrorCode::kInvalidArgument,
                 "the GPU budget of " + std::to_string(gpu_budget) + " bytes is below the level's fixed GPU bytes, " +
                     std::to_string(p.fixed_bytes) + " (the object atlas for " + std::to_string(std::max<std::size_t>(atlas_blocks, 1)) +
                     " objects, " + std::to_string(p.atlas_bytes) + " bytes, its largest cell's " +
                     std::to_string(cell / p.slot_bytes) + " probe slots of " + std::to_string(slot_probes) + ", " +
                     std::to_string(cell) + " bytes, and the vertex records of its largest vertex-lit mesh, " +
                     std::to_string(p.luminance_fixed_bytes) + " bytes)"};
  }
  // What is left after the fixed bytes goes to the two pools in proportion to what each lacks
  // to hold the whole level. In double: the bytes of any level stay far below 2^53, and IEEE
  // arithmetic gives every machine the same split.
  const std::uint64_t spare = gpu_budget - p.fixed_bytes;
  const std::uint64_t lack_records = p.luminance_level_bytes - p.luminance_fixed_bytes;
  const std::uint64_t level_probe_bytes = slots.total * p.slot_bytes;
  const std::uint64_t lack_probes = level_probe_bytes > cell ? level_probe_bytes - cell : 0;
  std::uint64_t extra = 0;
  if (lack_records > 0) {
    const double share = static_cast<double>(lack_records) / static_cast<double>(lack_records + lack_probes);
    extra = std::min(lack_records, static_cast<std::uint64_t>(std::floor(static_cast<double>(spare) * share)));
  }
  p.luminance_pool_bytes = (p.luminance_fixed_bytes + extra) / LuminanceResidency::kRecordBytes *
                           LuminanceResidency::kRecordBytes;
  p.pool_budget_bytes = gpu_budget - p.atlas_bytes - p.luminance_pool_bytes;
  p.pool_slots = slots_within(world, p.pool_budget_bytes, slot_probes);  // >= the cell's slots: checked above
  p.pool_bytes = p.pool_slots * p.slot_bytes;
  p.allocated_bytes = p.pool_bytes + p.atlas_bytes + p.luminance_pool_bytes;
  return p;
}

std::vector<ProbeRange> ProbeResidency::changed_probe_ranges() const {
  std::vector<ProbeRange> out;
  for (std::uint32_t s : changed_) {
    const std::uint64_t first = std::uint64_t{s} * slot_probes_;
    if (!out.empty() && out.back().first + out.back().count == first) {
      out.back().count += slot_probes_;
    } else {
      out.push_back({first, slot_probes_});
    }
  }
  return out;
}

std::uint64_t ProbeResidency::host_bytes() const {
  return pool_->positions.size() * sizeof(format::ProbePosition) + pool_->sh.size() * sizeof(codec::ProbeShRecord) +
         pool_->occlusion.size() * sizeof(codec::OcclusionRecord);
}

Result<std::unique_ptr<ProbeResidency>> ProbeResidency::create(const runtime::World& world,
                                                               const ResidencyOptions& options) {
  if (options.slot_probes == 0 || options.slot_probes > kMaxSlotProbes) {
    return Error{ErrorCode::kInvalidArgument,
                 "residency: slot_probes " + std::to_string(options.slot_probes) + " is not in 1..65536"};
  }
  if (!std::isfinite(options.poison)) return Error{ErrorCode::kInvalidArgument, "residency: the poison must be finite"};
  std::unique_ptr<ProbeResidency> r(new ProbeResidency());
  r->options_ = options;
  r->slot_probes_ = options.slot_probes;
  const runtime::ProbeData probes = world.probes();
  r->occlusion_ = !probes.occlusion.empty();
  r->occlusion_max_distance_ = probes.occlusion_max_distance;
  r->occlusion_model_ = probes.occlusion_model;
  r->normal_bias_ = world.static_normal_bias();
  const std::uint64_t per_slot = slot_bytes(options.slot_probes);
  const std::uint64_t fixed = fixed_gpu_bytes(world, options.slot_probes);
  if (options.budget_bytes < fixed) {
    return Error{ErrorCode::kInvalidArgument,
                 "residency: the GPU budget of " + std::to_string(options.budget_bytes) +
                     " bytes is below the level's fixed GPU bytes, " + std::to_string(fixed) + " (its largest cell takes " +
                     std::to_string(fixed / per_slot) + " slots of " + std::to_string(options.slot_probes) + " probes, " +
                     std::to_string(per_slot) + " bytes each)"};
  }
  const std::uint64_t slots = slots_within(world, options.budget_bytes, options.slot_probes);

  const std::size_t n = static_cast<std::size_t>(slots) * options.slot_probes;
  auto pool = std::make_shared<Pool>();
  pool->positions.resize(n);
  pool->sh.resize(n);
  if (r->occlusion_) pool->occlusion.resize(n);
  r->pool_ = std::move(pool);
  codec::Sh3Rgb poison;
  poison.c[0] = glm::vec3(options.poison * std::sqrt(4.0f * codec::kPi));
  r->poison_sh_ = codec::encode_probe_sh(poison);
  r->free_slots_.reserve(static_cast<std::size_t>(slots));
  for (auto s = static_cast<std::uint32_t>(slots); s-- > 0;) {  // slot 0 handed out first
    r->poison_slot(s);
    r->free_slots_.push_back(s);
  }
  r->stats_.slots_total = static_cast<std::uint32_t>(slots);
  r->stats_.pool_bytes = slots * per_slot;
  return r;
}

void ProbeResidency::poison_slot(std::uint32_t slot) {
  const std::size_t first = std::size_t{slot} * slot_probes_;
  for (std::size_t k = first; k < first + slot_probes_; ++k) {
    pool_->positions[k] = format::ProbePosition{{0.0f, 0.0f, 0.0f}, 0u};  // invalid: no lookup takes it
    pool_->sh[k] = poison_sh_;
    if (occlusion_) pool_->occlusion[k] = codec::OcclusionRecord{};
  }
}

ResidencyStats ProbeResidency::sync(const runtime::World& world, const glm::vec3& camera) {
  stats_.cells_uploaded = stats_.cells_evicted = 0;
  stats_.uploaded_bytes = 0;
  changed_.clear();
  const std::span<const std::uint32_t> resident = world.resident_cells();  // ascending
  // 1. What the World no longer holds leaves the pool: poisoned, then free for reuse.
  for (auto it = cells_.begin(); it != cells_.end();) {
    if (std::binary_search(resident.begin(), resident.end(), it->first)) {
      ++it;
      continue;
    }
    for (std::uint32_t s : it->second) {
      poison_slot(s);
      free_slots_.push_back(s);
      changed_.push_back(s);
    }
    it = cells_.erase(it);
    ++stats_.cells_evicted;
  }
  // 2. What it holds and the pool lacks, nearest first, while the cap and the slots allow.
  std::vector<std::pair<float, std::uint32_t>>& waiting = waiting_;
  waiting.clear();
  for (std::uint32_t c : resident) {
    if (cells_.count(c) != 0) continue;
    const runtime::Residency::Cell rc = world.cell_residency(c);
    waiting.emplace_back(runtime::distance_to_box(camera, rc.bounds_min, rc.bounds_max), c);
  }
  std::sort(waiting.begin(), waiting.end());
  const runtime::ProbeData probes = world.probes();
  const std::uint64_t per_probe = sizeof(GpuProbe);
  std::size_t next = 0;
  for (; next < waiting.size(); ++next) {
    const std::uint32_t c = waiting[next].second;
    const runtime::CellInfo cell = world.cell(c).value();  // c < cell_count: the World listed it
    const std::uint32_t need = (cell.probe_count + slot_probes_ - 1) / slot_probes_;
    const std::uint64_t bytes = std::uint64_t{cell.probe_count} * per_probe;
    if (need > free_slots_.size()) break;
    if (stats_.cells_uploaded > 0 && stats_.uploaded_bytes + bytes > options_.upload_bytes_per_frame) break;
    std::vector<std::uint32_t> slots;
    slots.reserve(need);
    for (std::uint32_t k = 0; k < need; ++k) {
      slots.push_back(free_slots_.back());
      changed_.push_back(free_slots_.back());
      free_slots_.pop_back();
    }
    for (std::uint32_t k = 0; k < cell.probe_count; ++k) {
      const std::size_t at = std::size_t{slots[k / slot_probes_]} * slot_probes_ + k % slot_probes_;
      pool_->positions[at] = probes.positions[cell.first_probe + k];
      pool_->sh[at] = probes.sh[cell.first_probe + k];
      if (occlusion_) pool_->occlusion[at] = probes.occlusion[cell.first_probe + k];
    }
    cells_.emplace(c, std::move(slots));
    ++stats_.cells_uploaded;
    stats_.uploaded_bytes += bytes;
  }
  stats_.total_uploaded_bytes += stats_.uploaded_bytes;
  stats_.cells_waiting = static_cast<std::uint32_t>(waiting.size() - next);
  stats_.cells_mirrored = static_cast<std::uint32_t>(cells_.size());
  stats_.slots_used = stats_.slots_total - static_cast<std::uint32_t>(free_slots_.size());
  stats_.used_bytes = std::uint64_t{stats_.slots_used} * slot_bytes(slot_probes_);
  std::sort(changed_.begin(), changed_.end());
  changed_.erase(std::unique(changed_.begin(), changed_.end()), changed_.end());
  return stats_;
}

ProbeRecords ProbeResidency::records() const {
  ProbeRecords r;
  r.positions = pool_->positions;
  r.sh = pool_->sh;
  r.occlusion = pool_->occlusion;
  r.occlusion_max_distance = occlusion_max_distance_;
  r.occlusion_model = occlusion_model_;
  r.normal_bias = normal_bias_;
  r.owner = pool_;
  return r;
}

std::span<const std::uint32_t> ProbeResidency::cell_slots(std::uint32_t cell) const {
  auto it = cells_.find(cell);
  if (it == cells_.end()) return {};
  return it->second;
}

}  // namespace overcast::render

namespace overcast::render {

// ---- the vertex-record pool -------------------------------------------------------------------

namespace {
bool vertex_lit(const runtime::MeshInfo& m) { return m.lighting == format::MeshLighting::kVertex && m.entry.vertex_count > 0; }

// Calls f(mesh index, MeshInfo) for every vertex-lit mesh of cell `c`'s mesh range.
template <typename F>
void for_vertex_meshes(const runtime::World& world, std::uint32_t c, F&& f) {
  auto cell = world.cell(c);
  if (!cell) return;
  for (std::uint32_t m = cell->first_mesh; m < cell->first_mesh + cell->mesh_count; ++m) {
    auto mesh = world.mesh(m);
    if (mesh && vertex_lit(*mesh)) f(m, *mesh);
  }
}
}  // namespace

namespace {
RecordTotals record_totals(const runtime::World& world) {
  RecordTotals t;
  for (std::uint32_t m = 0; m < world.mesh_count(); ++m) {
    auto mesh = world.mesh(m);
    if (!mesh || !vertex_lit(*mesh)) continue;
    t.largest = std::max<std::uint64_t>(t.largest, mesh->entry.vertex_count);
    t.total += mesh->entry.vertex_count;
  }
  return t;
}
}  // namespace

std::uint64_t LuminanceResidency::fixed_gpu_bytes(const runtime::World& world) {
  return record_totals(world).largest * kRecordBytes;
}

std::uint64_t LuminanceResidency::level_bytes(const runtime::World& world) {
  return record_totals(world).total * kRecordBytes;
}

Result<std::unique_ptr<LuminanceResidency>> LuminanceResidency::create(const runtime::World& world,
                                                                       const LuminanceResidencyOptions& options) {
  const RecordTotals totals = record_totals(world);
  const std::uint64_t fixed = totals.largest * kRecordBytes;
  if (options.budget_bytes < fixed) {
    return Error{ErrorCode::kInvalidArgument, "residency: the vertex-record budget of " +
                                                  std::to_string(options.budget_bytes) +
                                                  " bytes is below the level's largest vertex-lit mesh, " +
                                                  std::to_string(fixed) + " bytes"};
  }
  std::unique_ptr<LuminanceResidency> r(new LuminanceResidency());
  const std::uint64_t records = std::min(options.budget_bytes / kRecordBytes, totals.total);
  r->poison_.bits = options.poison;
  r->pool_.assign(static_cast<std::size_t>(records), r->poison_);
  if (records > 0) r->free_.emplace(0, records);
  r->stats_.pool_bytes = r->pool_bytes();
  return r;
}

std::uint64_t LuminanceResidency::first(std::uint32_t mesh) const {
  auto it = meshes_.find(mesh);
  return it == meshes_.end() ? Mesh::kNoRecords : it->second.first;
}

void LuminanceResidency::release(std::uint64_t first, std::uint64_t count) {
  std::fill_n(pool_.begin() + static_cast<std::ptrdiff_t>(first), count, poison_);
  changed_.push_back({first, count});
  auto next = free_.lower_bound(first);
  if (next != free_.end() && first + count == next->first) {  // merge with the range after
    count += next->second;
    next = free_.erase(next);
  }
  if (next != free_.begin()) {  // and with the one before
    auto prev = std::prev(next);
    if (prev->first + prev->second == first) {
      prev->second += count;
      return;
    }
  }
  free_.emplace(first, count);
}

LuminanceStats LuminanceResidency::sync(const runtime::World& world, const glm::vec3& camera, std::uint64_t upload_cap,
                                        bool first_upload) {
  stats_.meshes_uploaded = stats_.meshes_evicted = 0;
  stats_.uploaded_bytes = 0;
  changed_.clear();
  const std::span<const std::uint32_t> resident = world.resident_cells();  // ascending
  // 1. Meshes whose cell left give their range back.
  for (auto it = meshes_.begin(); it != meshes_.end();) {
    auto mesh = world.mesh(it->first);
    if (mesh && mesh->resident) {
      ++it;
      continue;
    }
    release(it->second.first, it->second.second);
    stats_.used_bytes -= it->second.second * kRecordBytes;
    it = meshes_.erase(it);
    ++stats_.meshes_evicted;
  }
  // 2. The resident cells' meshes the pool lacks, nearest cell first, while the cap and a free
  // range allow.
  std::vector<std::pair<float, std::uint32_t>>& waiting = waiting_;
  waiting.clear();
  stats_.wanted_bytes = stats_.used_bytes;  // the mirrored meshes, and those the pool lacks
  for (std::uint32_t c : resident) {
    const runtime::Residency::Cell rc = world.cell_residency(c);
    const float d = runtime::distance_to_box(camera, rc.bounds_min, rc.bounds_max);
    for_vertex_meshes(world, c, [&](std::uint32_t m, const runtime::MeshInfo& mesh) {
      if (!mesh.resident || meshes_.count(m) != 0) return;
      waiting.emplace_back(d, m);
      stats_.wanted_bytes += std::uint64_t{mesh.entry.vertex_count} * kRecordBytes;
    });
  }
  std::sort(waiting.begin(), waiting.end());
  std::size_t next = 0;
  for (; next < waiting.size(); ++next) {
    const std::uint32_t m = waiting[next].second;
    const runtime::MeshInfo mesh = world.mesh(m).value();  // listed by its resident cell
    const std::uint64_t count = mesh.entry.vertex_count, bytes = count * kRecordBytes;
    const std::uint64_t cap_left = upload_cap - std::min(upload_cap, stats_.uploaded_bytes);
    const bool frames_first = first_upload && stats_.meshes_uploaded == 0;  // goes up whatever its size
    if (bytes > cap_left && !frames_first) break;
    auto range = std::find_if(free_.begin(), free_.end(), [&](const auto& f) { return f.second >= count; });
    if (range == free_.end()) break;
    const std::uint64_t first = range->first;
    const std::uint64_t rest = range->second - count;
    free_.erase(range);
    if (rest > 0) free_.emplace(first + count, rest);
    std::copy(mesh.vertices.begin(), mesh.vertices.end(), pool_.begin() + static_cast<std::ptrdiff_t>(first));
    changed_.push_back({first, count});
    meshes_.emplace(m, std::make_pair(first, count));
    ++stats_.meshes_uploaded;
    stats_.uploaded_bytes += bytes;
    stats_.used_bytes += bytes;
  }
  stats_.total_uploaded_bytes += stats_.uploaded_bytes;
  stats_.meshes_waiting = static_cast<std::uint32_t>(waiting.size() - next);
  stats_.meshes_mirrored = static_cast<std::uint32_t>(meshes_.size());
  // Ascending and merged: an evicted range and the mesh that took it are listed once.
  std::sort(changed_.begin(), changed_.end(), [](const RecordRange& a, const RecordRange& b) { return a.first < b.first; });
  std::size_t kept = 0;  // merged in place: changed_[0, kept) are the merged ranges so far
  for (std::size_t i = 0; i < changed_.size(); ++i) {
    const RecordRange r = changed_[i];
    if (kept > 0 && changed_[kept - 1].first + changed_[kept - 1].count >= r.first) {
      RecordRange& last = changed_[kept - 1];
      last.count = std::max(last.first + last.count, r.first + r.count) - last.first;
    } else {
      changed_[kept++] = r;
    }
  }
  changed_.resize(kept);
  return stats_;
}

}  // namespace overcast::render
