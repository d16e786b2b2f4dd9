// The consistency rules of spec/container.md section 5.2, shared by validate(), read_bake() and
// bake_sections() (so the writer can never produce a file the validator rejects).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <overcast/format/container.hpp>

namespace overcast::format::detail {

enum LightingSlot : std::size_t {
  kSlotMetadata,
  kSlotProbeLayout,
  kSlotProbeSh,
  kSlotOcclusion,
  kSlotMeshTable,
  kSlotVertex,
  kSlotStreaming,
  kSlotAuthoringSh,
  kSlotAuthoringOcclusion,
  kSlotAuthoringVertex,
  kSlotMeshLighting,
  kSlotCount
};

/// Slot of a known section type, or kSlotCount for unknown types.
std::size_t lighting_slot(std::uint32_t type);

/// The table values spec/container.md section 5 fixes per type.
struct SectionShape {
  std::uint32_t type;
  bool required;
  std::uint32_t record_size;
  std::uint64_t header_bytes;
};
const SectionShape& section_shape(std::size_t slot);

/// Decoded payloads of the known sections present (info[slot] == nullptr when absent).
struct LightingPayloads {
  std::array<const SectionInfo*, kSlotCount> info{};
  std::array<std::span<const std::byte>, kSlotCount> payload{};
  /// Present but unreadable (hash or decode failed, already reported): counts as present, its
  /// payload is not checked, and neither is any rule that needs it.
  std::array<bool, kSlotCount> damaged{};
  /// false: the per-probe position checks (rule 4: every position finite; rule 7: inside its
  /// cell's bounds and coordinate box) are left to the caller (LightingViewOptions).
  bool probe_positions = true;
};

/// Appends one OVC0011 diagnostic per broken rule (offsets are file offsets: exact for
/// uncompressed sections, the section start for compressed ones).
void check_lighting(const LightingPayloads& p, std::vector<Diagnostic>& out);

}  // namespace overcast::format::detail
