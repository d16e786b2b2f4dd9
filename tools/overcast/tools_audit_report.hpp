// The whole of `overcast audit` but its printing: a file's accounting, the peak resident set
// (everything loaded, the worst case over positions for a radius, or a camera path replayed through
// the runtime's streaming pool), the overages against a budget and the GPU side, and the --json
// document. `audit` and the Python module (python/) call it, so both report the same bytes.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <overcast/format/container.hpp>
#include <overcast/format/result.hpp>
#include <overcast/render/residency.hpp>
#include <overcast/runtime/world.hpp>
#include "tools_audit.hpp"
#include "tools_budget.hpp"
#include "tools_gpu_audit.hpp"

namespace overcast::tools {

struct AuditRequest {
  std::string file;
  std::string budget = "ps4";          ///< parse_budget_argument's grammar
  std::vector<glm::vec3> camera_path;  ///< one position per frame; empty: no path
  std::optional<float> radius;         ///< metres; default with a path: 2 cells
  std::uint32_t atlas_blocks = runtime::WorldOptions{}.atlas_blocks;
  std::uint32_t slot_probes = render::ResidencyOptions{}.slot_probes;
};

struct AuditReport {  // NOLINT(bugprone-exception-escape): the implicit members are nlohmann::json's, std::string's and vectors'; nothing here adds a throw
  std::string file;
  Budget budget;
  Accounting accounting;
  std::uint16_t version_major = 0, version_minor = 0;
  std::uint64_t file_size = 0;
  CategoryBytes peak{};
  std::string mode;  ///< "all-resident", "worst-case-radius" or "camera-path"
  float radius = 0.0f;
  std::uint64_t frames = 0;
  nlohmann::json streaming;  ///< the "streaming" object of --json
  std::vector<std::uint64_t> resident_per_frame;
  std::vector<std::string> warnings;  ///< camera positions away from every cell
  std::vector<Overage> overages;
  std::optional<GpuAudit> gpu;
  bool gpu_fits = true;
  bool fits = true;
};

/// Audits request.file. Errors: the budget text, the file (open, view_lighting, residency), a
/// GPU budget below the level's fixed bytes; `internal` is set when the streaming pool refused
/// what the accounting holds (a bug, not an input).
format::Result<AuditReport> audit_report(const AuditRequest& request, bool& internal);
/// The same on a container already open (request.file names it in the report and in errors).
format::Result<AuditReport> audit_report(const AuditRequest& request, const format::Container& container, bool& internal);

/// The --json document of `audit` (spec/budgets.md, "Report"), without the "svg" key.
nlohmann::json audit_json(const AuditReport& report);

}  // namespace overcast::tools
