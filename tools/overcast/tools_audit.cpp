#include "tools_audit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/common.hpp>

#include <overcast/format/csv.hpp>

namespace overcast::tools {
namespace {

using format::Error;
using format::ErrorCode;
using format::SectionType;

constexpr int idx(Category c) { return static_cast<int>(c); }

std::uint64_t record_size_or(const format::SectionInfo* s, std::uint64_t fallback) {
  if (s == nullptr) return 0;
  if (s->record_size != 0) return s->record_size;
  return fallback;
}

const format::SectionInfo* find(const std::vector<format::SectionInfo>& v, SectionType t) {
  for (const auto& s : v) {
    if (s.type == static_cast<std::uint32_t>(t)) return &s;
  }
  return nullptr;
}

}  // namespace

SectionBytes classify_section(const format::SectionInfo& s) {
  SectionBytes b;
  b.type = s.type;
  b.name = format::section_type_name(s.type);
  b.stored = s.stored_size;
  b.decoded = s.decoded_size;
  switch (static_cast<SectionType>(s.type)) {
    case SectionType::kProbeLayout:
    case SectionType::kProbeSh: b.category = Category::kProbes; break;
    case SectionType::kProbeOcclusion: b.category = Category::kOcclusion; break;
    case SectionType::kMeshTable:
    case SectionType::kVertexLuminance: b.category = Category::kVertexLighting; break;
    case SectionType::kStreamingIndex: break;  // resident, of no category
    default: return b;  // metadata, authoring, unknown: the runtime never loads them
  }
  b.resident = true;
  return b;
}

format::Result<Accounting> account(const AuditInput& input) {
  Accounting a;
  a.cell_size = input.streaming.cell_size;
  for (const auto& s : input.sections) {
    SectionBytes b = classify_section(s);
    a.file_bytes += b.stored;
    if (b.resident) {
      if (b.category) a.resident_total[idx(*b.category)] += b.decoded;
      a.resident_total[idx(Category::kTotal)] += b.decoded;
    } else {
      a.not_resident_bytes += b.decoded;
    }
    a.sections.push_back(std::move(b));
  }

  const auto* layout = find(input.sections, SectionType::kProbeLayout);
  const auto* sh = find(input.sections, SectionType::kProbeSh);
  const auto* occ = find(input.sections, SectionType::kProbeOcclusion);
  const auto* mesh = find(input.sections, SectionType::kMeshTable);
  const auto* vtx = find(input.sections, SectionType::kVertexLuminance);
  const std::uint64_t per_probe = (layout ? sizeof(format::ProbePosition) : 0) + record_size_or(sh, 24);
  const std::uint64_t per_probe_occ = record_size_or(occ, 8);
  const std::uint64_t per_mesh = record_size_or(mesh, sizeof(format::MeshEntry));
  const std::uint64_t per_vertex = record_size_or(vtx, 4);
  const std::uint64_t probe_records = sh ? sh->record_count : 0;
  const std::uint64_t mesh_records = mesh ? mesh->record_count : 0;
  const std::uint64_t vertex_records = vtx ? vtx->record_count : 0;

  CategoryBytes in_cells{};
  for (std::size_t i = 0; i < input.cells.size(); ++i) {
    const auto& c = input.cells[i];
    const std::string where = "streaming cell " + std::to_string(i);
    if (std::uint64_t{c.first_probe} + c.probe_count > probe_records) {
      return Error{ErrorCode::kBadSectionContent, 0, where + " claims probes " + std::to_string(c.first_probe) +
                   ".." + std::to_string(std::uint64_t{c.first_probe} + c.probe_count) + " of " +
                   std::to_string(probe_records)};
    }
    if (std::uint64_t{c.first_mesh} + c.mesh_count > mesh_records) {
      return Error{ErrorCode::kBadSectionContent, 0, where + " claims meshes beyond the mesh table (" +
                   std::to_string(mesh_records) + ")"};
    }
    if (c.vertex_count > vertex_records || c.first_vertex > vertex_records - c.vertex_count) {
      return Error{ErrorCode::kBadSectionContent, 0, where + " claims vertices beyond the vertex luminance section (" +
                   std::to_string(vertex_records) + ")"};
    }
    CellBytes cb;
    cb.index = static_cast<std::uint32_t>(i);
    cb.coord = {c.coord[0], c.coord[1], c.coord[2]};
    cb.probes = c.probe_count;
    cb.meshes = c.mesh_count;
    cb.vertices = c.vertex_count;
    cb.bounds_min = {c.bounds_min[0], c.bounds_min[1], c.bounds_min[2]};
    cb.bounds_max = {c.bounds_max[0], c.bounds_max[1], c.bounds_max[2]};
    cb.bytes[idx(Category::kProbes)] = c.probe_count * per_probe;
    cb.bytes[idx(Category::kOcclusion)] = occ ? c.probe_count * per_probe_occ : 0;
    cb.bytes[idx(Category::kVertexLighting)] = c.mesh_count * per_mesh + c.vertex_count * per_vertex;
    cb.bytes[idx(Category::kAtlas)] = 0;
    for (int k = 0; k < idx(Category::kTotal); ++k) {
      cb.bytes[idx(Category::kTotal)] += cb.bytes[k];
      in_cells[k] += cb.bytes[k];
    }
    in_cells[idx(Category::kTotal)] += cb.bytes[idx(Category::kTotal)];
    a.cells.push_back(cb);
  }
  for (int k = 0; k < kCategoryCount; ++k) {
    // Cells can only own what the sections hold; a shortfall means overlapping cell ranges.
    if (in_cells[k] > a.resident_total[k]) {
      return Error{ErrorCode::kBadSectionContent, 0,
                   "streaming cells account for more " + std::string(category_label(static_cast<Category>(k))) +
                   " bytes (" + std::to_string(in_cells[k]) + ") than the file holds (" +
                   std::to_string(a.resident_total[k]) + "): overlapping cell ranges"};
    }
    a.always_resident[k] = a.resident_total[k] - in_cells[k];
  }
  if (input.cells.empty()) a.always_resident = a.resident_total;
  return a;
}

float distance_to_box(const glm::vec3& p, const glm::vec3& lo, const glm::vec3& hi) {
  const float dx = std::max({lo.x - p.x, 0.0f, p.x - hi.x});
  const float dy = std::max({lo.y - p.y, 0.0f, p.y - hi.y});
  const float dz = std::max({lo.z - p.z, 0.0f, p.z - hi.z});
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

CategoryBytes resident_at(const Accounting& a, const glm::vec3& p, float radius) {
  CategoryBytes r = a.always_resident;
  for (const auto& c : a.cells) {
    if (distance_to_box(p, c.bounds_min, c.bounds_max) <= radius) {
      for (int k = 0; k < kCategoryCount; ++k) r[k] += c.bytes[k];
    }
  }
  return r;
}

WorstCase worst_case_resident(const Accounting& a, float radius, float step, std::uint64_t max_positions) {
  WorstCase w;
  w.achieved = a.always_resident;
  w.upper_bound = a.always_resident;
  if (a.cells.empty()) return w;
  radius = std::max(radius, 0.0f);
  glm::vec3 lo(std::numeric_limits<float>::max());
  glm::vec3 hi(std::numeric_limits<float>::lowest());
  float cell_extent = 0.0f;
  for (const auto& c : a.cells) {
    lo = glm::min(lo, c.bounds_min);
    hi = glm::max(hi, c.bounds_max);
    const glm::vec3 e = c.bounds_max - c.bounds_min;
    cell_extent = std::max({cell_extent, e.x, e.y, e.z});
  }
  if (step <= 0.0f) {
    const float base = std::max(std::min(radius > 0.0f ? radius : cell_extent, cell_extent > 0.0f ? cell_extent : radius), 1e-3f);
    step = base / 8.0f;
  }
  const float slack = step * std::sqrt(3.0f) * 0.5f;
  lo -= glm::vec3(radius + slack);
  hi += glm::vec3(radius + slack);
  // Grow the step until the grid fits the sample cap (the bound stays valid at any step).
  std::array<std::uint64_t, 3> n{};
  for (;;) {
    for (int k = 0; k < 3; ++k) n[k] = static_cast<std::uint64_t>(std::floor((hi[k] - lo[k]) / step)) + 1;
    if (n[0] * n[1] * n[2] <= max_positions) break;
    step *= 1.25f;
  }
  const float grown = radius + step * std::sqrt(3.0f) * 0.5f;
  const std::uint64_t total = n[0] * n[1] * n[2];
  std::vector<CategoryBytes> exact(total);
  std::vector<CategoryBytes> bound(total);
  // Each cell touches only the samples within `grown` of its box: cost is per cell, not per
  // cell x sample.
  for (const auto& c : a.cells) {
    std::array<std::uint64_t, 3> b0{}, b1{};
    for (int k = 0; k < 3; ++k) {
      const float f0 = std::floor((c.bounds_min[k] - grown - lo[k]) / step);
      const float f1 = std::ceil((c.bounds_max[k] + grown - lo[k]) / step);
      b0[k] = static_cast<std::uint64_t>(std::max(0.0f, f0));
      b1[k] = std::min(n[k] - 1, static_cast<std::uint64_t>(std::max(0.0f, f1)));
    }
    for (std::uint64_t z = b0[2]; z <= b1[2]; ++z) {
      for (std::uint64_t y = b0[1]; y <= b1[1]; ++y) {
        for (std::uint64_t x = b0[0]; x <= b1[0]; ++x) {
          const glm::vec3 p = lo + glm::vec3(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)) * step;
          const float d = distance_to_box(p, c.bounds_min, c.bounds_max);
          if (d > grown) continue;
          const std::uint64_t i = (z * n[1] + y) * n[0] + x;
          for (int k = 0; k < kCategoryCount; ++k) bound[i][k] += c.bytes[k];
          if (d <= radius) {
            for (int k = 0; k < kCategoryCount; ++k) exact[i][k] += c.bytes[k];
          }
        }
      }
    }
  }
  CategoryBytes best_exact{};
  CategoryBytes best_bound{};
  std::uint64_t best_total_at = 0;
  for (std::uint64_t i = 0; i < total; ++i) {
    for (int k = 0; k < kCategoryCount; ++k) {
      best_bound[k] = std::max(best_bound[k], bound[i][k]);
      if (exact[i][k] > best_exact[k]) {
        best_exact[k] = exact[i][k];
        if (k == idx(Category::kTotal)) best_total_at = i;
      }
    }
  }
  for (int k = 0; k < kCategoryCount; ++k) {
    w.achieved[k] += best_exact[k];
    w.upper_bound[k] += best_bound[k];
  }
  const std::uint64_t x = best_total_at % n[0];
  const std::uint64_t y = (best_total_at / n[0]) % n[1];
  const std::uint64_t z = best_total_at / (n[0] * n[1]);
  w.where = lo + glm::vec3(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)) * step;
  w.step = step;
  w.positions = total;
  return w;
}

format::Result<std::vector<glm::vec3>> parse_camera_path(std::string_view text, const std::string& name) {
  // spec/interchange.md, "CSV rules": an optional header, then x,y,z per line.
  format::CsvReader reader(text, name);
  if (auto h = reader.read_header(format::CsvHeaderRule::kOptional); !h) return h.error();
  std::vector<glm::vec3> out;
  format::CsvRecord rec;
  while (reader.next(rec)) {
    float v[3];
    if (auto r = format::csv_floats(reader, rec, v, "x,y,z"); !r) return r.error();
    out.emplace_back(v[0], v[1], v[2]);
  }
  if (out.empty()) return reader.error("the camera path has no positions");
  return out;
}

std::vector<Overage> overages(const CategoryBytes& peak, const Budget& budget) {
  std::vector<Overage> out;
  for (int k = 0; k < kCategoryCount; ++k) {
    const auto c = static_cast<Category>(k);
    if (budget[c] && peak[k] > *budget[c]) out.push_back({c, peak[k], *budget[c]});
  }
  return out;
}

format::Result<void> apply_residency(Accounting& a, const runtime::World& world) {
  const runtime::Residency& r = world.residency();
  const std::size_t cells = world.cell_count();
  if (a.cells.empty() && cells == 1) {
    a.cells.emplace_back();  // no streaming index: the runtime streams the file as one cell
  }
  if (a.cells.size() != cells) {
    return Error{ErrorCode::kInvalidArgument, 0, "the runtime sees " + std::to_string(cells) +
                 " streaming cells, the streaming index " + std::to_string(a.cells.size())};
  }
  auto to_categories = [](const runtime::Residency::Bytes& b) {
    CategoryBytes c{};
    c[idx(Category::kProbes)] = b[runtime::Residency::kProbes];
    c[idx(Category::kOcclusion)] = b[runtime::Residency::kOcclusion];
    c[idx(Category::kVertexLighting)] = b[runtime::Residency::kVertexLighting];
    c[idx(Category::kAtlas)] = b[runtime::Residency::kAtlas];
    c[idx(Category::kTotal)] = runtime::Residency::total(b);  // kOther counts in the total only
    return c;
  };
  a.always_resident = to_categories(r.fixed);
  a.resident_total = a.always_resident;
  for (std::size_t i = 0; i < a.cells.size(); ++i) {
    const runtime::Residency::Cell rc = world.cell_residency(static_cast<std::uint32_t>(i));
    a.cells[i].bytes = to_categories(rc.bytes);
    a.cells[i].bounds_min = rc.bounds_min;
    a.cells[i].bounds_max = rc.bounds_max;
    for (int k = 0; k < kCategoryCount; ++k) a.resident_total[k] += a.cells[i].bytes[k];
  }
  return {};
}

format::Result<Accounting> audit_file(const std::string& path, const format::Container& container,
                                      std::uint32_t atlas_blocks) {
  auto view = format::view_lighting(container);
  if (!view) return Error{view.error().code, view.error().offset, path + ": " + format::to_string(view.error())};
  AuditInput input;
  input.sections.assign(container.sections().begin(), container.sections().end());
  input.streaming = view->streaming;
  input.cells.assign(view->cells.begin(), view->cells.end());
  auto acc = account(input);
  if (!acc) return Error{acc.error().code, acc.error().offset, path + ": " + acc.error().message};
  // What the runtime holds: the file opened as an engine opens it (its probe index, atlas and
  // decoded sections included), so the audit counts the bytes the streaming pool enforces.
  runtime::WorldOptions wo;
  wo.atlas_blocks = atlas_blocks;
  wo.worker_thread = false;
  auto world = runtime::World::from_memory(container.bytes(), wo);
  if (!world) return Error{ErrorCode::kBadSectionContent, 0, path + ": " + world.error().message};
  if (auto ok = apply_residency(*acc, **world); !ok) {
    return Error{ok.error().code, 0, path + ": " + ok.error().message};
  }
  return acc;
}

}  // namespace overcast::tools
