// Memory budgets for `overcast audit` (spec/budgets.md): a byte count with a unit, a budget JSON
// file, or the built-in `ps4` preset, each with optional per-category overrides.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <overcast/format/result.hpp>

namespace overcast::tools {

/// The audited memory categories, in report order. "total" is every resident byte, including the
/// small always-resident tables that belong to no category (streaming index, layout header).
enum class Category : int { kProbes = 0, kOcclusion, kVertexLighting, kAtlas, kTotal };
inline constexpr int kCategoryCount = 5;

/// Stable JSON / budget-file key of a category ("probes", "occlusion", "vertex_lighting",
/// "atlas", "total").
std::string_view category_key(Category c);
/// Human label ("vertex lighting").
std::string_view category_label(Category c);

/// Limits in bytes; an empty entry means "no limit for this category".
struct Budget {
  std::array<std::optional<std::uint64_t>, kCategoryCount> limit{};
  /// The renderer's device memory for streamed lighting (key "gpu"): the probe residency's pool
  /// and the object atlas, in the device layout (render/gpu_layout.hpp). Not part of "total",
  /// which is what the runtime holds on the CPU side.
  std::optional<std::uint64_t> gpu;
  std::string source;  ///< where the numbers came from, for reports ("ps4 preset", a file name)
  std::optional<std::uint64_t>& operator[](Category c) { return limit[static_cast<int>(c)]; }
  const std::optional<std::uint64_t>& operator[](Category c) const { return limit[static_cast<int>(c)]; }
};

/// Parses "48MiB", "1.5 GB", "4096", "512KiB" to bytes. Units: B, KB/MB/GB/TB (powers of 1000),
/// KiB/MiB/GiB/TiB (powers of 1024), case-insensitive; no unit means bytes. Fractions are
/// rounded down to whole bytes. Rejects negative, non-finite, empty and > 2^63 values with a
/// message naming the text.
format::Result<std::uint64_t> parse_byte_size(std::string_view text);

/// "48.0 MiB" style: binary units, three significant digits; exact bytes below 1 KiB.
std::string format_bytes(std::uint64_t bytes);

/// The built-in preset `ps4` (numbers and their sources in spec/budgets.md).
Budget ps4_budget();

/// Parses a budget JSON document (spec/budgets.md): an object whose keys are category keys (or
/// "preset": "ps4" to start from the preset); each value a byte count as a number or a string
/// with a unit. `name` is used in error messages.
format::Result<Budget> parse_budget_json(std::string_view json_text, const std::string& name);

/// The --budget argument: "ps4", "ps4:probes=8MiB,total=64MiB", "48MiB" (total only), or a path
/// to a budget JSON file (read here). Errors name the argument or file and the problem.
format::Result<Budget> parse_budget_argument(const std::string& argument);

}  // namespace overcast::tools
