// The points of `overcast sample`: the points file (one point per line, x,y,z,nx,ny,nz: metres,
// any non-zero normal, after an optional header; blank lines and # comments are skipped: the CSV
// rules of spec/interchange.md, format/csv.hpp), and the sampling itself, which the command and
// the Python module share.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/codec/records.hpp>
#include <overcast/format/result.hpp>
#include <overcast/runtime/world.hpp>

namespace overcast::tools {

struct SamplePoint {
  glm::vec3 p{0.0f};  ///< metres
  glm::vec3 n{0.0f, 1.0f, 0.0f};  ///< unit normal (the file's, normalized)
};

/// Every point line must hold exactly 6 finite numbers and a normal of non-zero length. Errors
/// (kInvalidArgument) name `name`, the line number and what was there ("pts.csv:3: expected ...").
format::Result<std::vector<SamplePoint>> parse_sample_points(std::string_view text, const std::string& name);

/// A point with its normal normalized (in double, so any finite non-zero direction normalizes);
/// nullopt for a zero or non-finite normal. The parser and the Python module both make points so.
std::optional<SamplePoint> sample_point(const glm::vec3& p, const glm::vec3& n);

/// Opens `file` as `sample` does: a World with every cell loaded now (no worker thread, one atlas
/// block). Errors: the file, or "FILE: some streaming cells could not be loaded" (kLoadFailed).
runtime::Result<std::unique_ptr<runtime::World>> open_sampling_world(const std::string& file);
/// The same on a container's mapping (Container::bytes()), which must outlive the World; `name`
/// names it in errors.
runtime::Result<std::unique_ptr<runtime::World>> open_sampling_world(std::span<const std::byte> mapping,
                                                                     const std::string& name);

/// The baked irradiance at each point (spec/lighting.md units). at_surface: looked up off the
/// surface along n as the renderer lights static geometry (World::static_irradiance); else at the
/// point itself, as for a dynamic object (World::irradiance). Errors: the file has no valid probes.
runtime::Result<std::vector<glm::vec3>> sample_irradiance(const runtime::World& world, const std::vector<SamplePoint>& points,
                                                         bool at_surface, bool occlusion);

/// The irradiance a static vertex is shaded with, what `export` writes for it: looked up where the
/// renderer looks for static geometry (World::static_sample); a probe-lit mesh (by_probes) gets the
/// probes' irradiance at n, a hybrid one its record with the probes' chroma (runtime::shade_hybrid);
/// with no probe nearby, the record's luminance in white, and `fallback` is set.
glm::vec3 static_vertex_irradiance(const runtime::World& world, codec::VertexLuminanceRecord record,
                                   std::uint32_t record_version, const glm::vec3& p, const glm::vec3& n, bool by_probes,
                                   bool& fallback);

/// "N of M points lie more than S m (a probe spacing) outside the level's cells; ..." when points
/// lie more than one probe spacing outside every cell's box (their light is extrapolated).
std::optional<std::string> extrapolation_warning(const runtime::World& world, const std::vector<SamplePoint>& points);

}  // namespace overcast::tools
