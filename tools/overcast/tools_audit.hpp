// Memory accounting of `overcast audit` (spec/budgets.md, "What is counted"): bytes per category
// from a container's section table, bytes per streaming cell, and the resident set of a camera
// at a position for a streaming radius. Pure functions over plain data, so they are testable
// without a file.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/runtime/world.hpp>
#include "tools_budget.hpp"

namespace overcast::tools {

/// Bytes per category; index with Category. kTotal is the sum of all resident bytes.
using CategoryBytes = std::array<std::uint64_t, kCategoryCount>;

/// One section's contribution, for the report.
struct SectionBytes {
  std::uint32_t type = 0;
  std::string name;
  std::uint64_t stored = 0;   ///< bytes in the file
  std::uint64_t decoded = 0;  ///< bytes once loaded (what the runtime holds)
  bool resident = false;      ///< loaded by the runtime (authoring, metadata, unknown: no)
  std::optional<Category> category;  ///< empty for resident tables of no category (index)
};

struct CellBytes {
  std::uint32_t index = 0;
  std::array<std::int32_t, 3> coord{};
  std::uint32_t probes = 0;
  std::uint64_t vertices = 0;
  std::uint32_t meshes = 0;
  glm::vec3 bounds_min{0.0f};
  glm::vec3 bounds_max{0.0f};
  CategoryBytes bytes{};  ///< kTotal = sum of the others
};

/// What the audit needs from a container, decoded.
struct AuditInput {
  std::vector<format::SectionInfo> sections;
  format::StreamingIndexHeader streaming{};
  std::vector<format::StreamingCell> cells;
};

struct Accounting {
  std::vector<SectionBytes> sections;
  CategoryBytes resident_total{};   ///< everything loaded
  CategoryBytes always_resident{};  ///< bytes not owned by any cell (tables, headers)
  std::uint64_t file_bytes = 0;     ///< sum of stored section bytes
  std::uint64_t not_resident_bytes = 0;  ///< decoded bytes of sections the runtime does not load
  std::vector<CellBytes> cells;
  float cell_size = 0.0f;  ///< metres, of the streaming index header (its default without one)
};

/// Category of a section type and whether the runtime keeps it resident. Probe layout and SH are
/// "probes", occlusion is "occlusion", mesh table and vertex luminance are "vertex lighting", the
/// streaming index is resident without a category; metadata, authoring and unknown sections are
/// not resident.
SectionBytes classify_section(const format::SectionInfo& s);

/// Per-category bytes of the file and of every cell. Cell bytes use the record sizes of the
/// sections present (a cell's probes cost position + SH (+ occlusion when that section exists),
/// its meshes cost a mesh-table entry plus 4 bytes per vertex). Errors (kBadSectionContent) when
/// cells claim more records than the sections hold.
format::Result<Accounting> account(const AuditInput& input);

/// Euclidean distance from p to an axis-aligned box (0 inside).
float distance_to_box(const glm::vec3& p, const glm::vec3& lo, const glm::vec3& hi);

/// Resident bytes with the camera at p: always-resident bytes plus every cell whose bounds lie
/// within `radius` metres of p (spec/budgets.md, "Streaming model").
CategoryBytes resident_at(const Accounting& a, const glm::vec3& p, float radius);

/// Replaces the resident figures of `a` (resident_total, always_resident, every cell's bytes and
/// bounds) by what the runtime holds for the same file (World::residency and cell_residency: the probe
/// index, the atlas, decoded sections; spec/budgets.md), so the audit and the streaming pool
/// count the same bytes. A file without streaming cells gets the runtime's one cell.
/// kInvalidArgument when the cell counts disagree.
format::Result<void> apply_residency(Accounting& a, const runtime::World& world);

/// The audit of a file, for `audit` and `demo` alike: account() over its section table and
/// streaming index (format::view_lighting: every section hash and consistency rule checked), then
/// apply_residency() with the runtime's World opened on the same mapping (no worker thread,
/// `atlas_blocks` objects). `path` names the file in errors.
format::Result<Accounting> audit_file(const std::string& path, const format::Container& container,
                                      std::uint32_t atlas_blocks);

/// The worst case over every camera position. Positions are sampled on a grid of step `step`
/// covering every cell's bounds grown by the radius; `achieved` is the largest resident set seen
/// at a sampled position, `upper_bound` the same with the radius grown by half the grid diagonal,
/// which bounds every position in space (each lies within that distance of a sample).
struct WorstCase {
  CategoryBytes achieved{};     ///< per category, each its own maximum over positions
  CategoryBytes upper_bound{};
  glm::vec3 where{0.0f};        ///< sample position of the largest total
  float step = 0.0f;            ///< metres
  std::uint64_t positions = 0;  ///< samples evaluated
};
/// step <= 0 picks min(radius, cell size) / 8, grown until at most max_positions samples.
WorstCase worst_case_resident(const Accounting& a, float radius, float step = 0.0f,
                              std::uint64_t max_positions = 1u << 18);

/// A camera path: one position per frame (spec/budgets.md, "Camera paths").
format::Result<std::vector<glm::vec3>> parse_camera_path(std::string_view csv_text, const std::string& name);

/// One category over its limit.
struct Overage {
  Category category = Category::kTotal;
  std::uint64_t bytes = 0;
  std::uint64_t limit = 0;
};
std::vector<Overage> overages(const CategoryBytes& peak, const Budget& budget);

}  // namespace overcast::tools
