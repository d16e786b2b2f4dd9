// The per-pixel shading model both backends implement: the CPU reference in C++ here, the GPU in
// render/vulkan/shaders/shading.glsl, with the constants of constants_shading.hpp shared.
// Exposed so that tests can check each step against closed forms (spec/lighting.md) on its own.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <utility>
#include <vector>
#include <span>

#include <glm/vec3.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/runtime/atlas.hpp>
#include <overcast/runtime/lighting.hpp>
#include <overcast/runtime/probe_index.hpp>
#include <overcast/render/renderer.hpp>

namespace overcast::render {

/// The SH3 triple-product tensor restricted to a second factor of bands 0-1 (all the
/// hemisphere mask needs): table[k][i][j] = integral of y_i y_j y_k, j in 0..3. Its entries are
/// the codec's tensor (codec::sh3_triple_product_tensor, closed-form integrals); the Vulkan
/// backend uploads this same table, so the two backends use identical numbers.
using TripleMaskTable = std::array<std::array<std::array<float, 4>, 9>, 9>;
const TripleMaskTable& triple_mask_table();

// Masking and the dominant light are the codec's (codec::sh3_mask_hemisphere,
// codec::sh3_extract_dominant, codec::sh3_dominant_intensity): the CPU backend calls them and the
// shaders mirror them (tests/render/vulkan/shading_steps_test.cpp holds each shader step to them).
/// Runtime deringing: extracted fraction for cos(normal, pre-mask dominant direction)
/// (codec::runtime_dering_extraction, clamped to [0, 1]).
float dering_fraction(float n_dot_d);

/// Per-vertex hybrid luminance with the probes' chroma:
/// chroma(probe) * (base + directional * cosine * visibility), cosine from codec::hybrid_cosine
/// (1 for version-2 records, max(0, n.l) for version 1).
glm::vec3 combine_hybrid_lit(const codec::VertexLuminance& v, float cosine, float visibility,
                             const glm::vec3& probe_irradiance);

/// The pieces of a pixel's irradiance before the screen-space visibility is applied.
struct IrradianceTerms {
  glm::vec3 ambient{0.0f};          ///< irradiance of the (masked) remainder, >= 0
  glm::vec3 dominant_color{0.0f};   ///< irradiance of the extracted light at normal incidence
  glm::vec3 dominant_dir{0.0f, 1.0f, 0.0f};
  float n_dot_l = 0.0f;             ///< max(0, dot(n, dominant_dir))
  /// tan of the half-angle of the light lobe the dominant light stands for: the uniform cap of
  /// half-angle a whose band-1 / band-0 luminance ratio (its mean cosine, (1 + cos a) / 2) is the
  /// masked radiance's (lobe_tan_half of that ratio); 0 for a delta light, large for a flat one.
  float lobe_tan_half = 0.0f;
};

/// tan(acos(2 rho - 1)) of rho = (|band-1 luminance| / Y1) / (band-0 luminance / Y0), clamped
/// to [0, 1] (the mean cosine of a uniform cap), capped at 1e4 (a hemisphere or flatter); 1e4
/// when band 0 is not positive.
float lobe_tan_half(const codec::Sh3Rgb& radiance);
/// With all features on, equal to runtime::shade_probe_lit (ambient, pi c, direction).
IrradianceTerms irradiance_terms(const codec::Sh3Rgb& radiance, const glm::vec3& n,
                                 const Features& features);

// --- The volumetric atlas ------------------------------------------------------------------


/// The probe records of a scene with a nearest-probe index over all of them (built once): what
/// per-pixel probe lighting of static meshes evaluates. Empty when the scene has no records.
class ProbeField {
 public:
  ProbeField() = default;
  explicit ProbeField(const ProbeRecords& records);
  bool empty() const { return index_.size() == 0; }
  /// Radiance SH3 at a surface point p with unit normal n: the runtime's weights
  /// (runtime::probe_weights, orientation n) of the probes nearest to p + records.normal_bias n,
  /// blended (runtime::blend_probes). Zero when empty.
  codec::Sh3Rgb radiance(const glm::vec3& p, const glm::vec3& n, bool use_occlusion) const;
  /// The same blend at point q itself, with `orientation` as the orientation (unit, or zero) and
  /// the weights' options as given (radiance() turns the visible group off, as the shader does).
  codec::Sh3Rgb radiance_at(const glm::vec3& q, const glm::vec3& orientation, const runtime::WeightOptions& options) const;
  /// The static lookup's bias radiance() uses, metres.
  float normal_bias() const { return has_records_ ? records_.normal_bias : runtime::kStaticNormalBias; }
  runtime::ProbeData data() const;
  const runtime::ProbeIndex& index() const { return index_; }

 private:
  ProbeRecords records_;  // shares the records' owner: the field keeps them alive
  bool has_records_ = false;
  runtime::ProbeIndex index_;
};

/// The atlas of a scene's dynamic objects (spec/lighting.md 11): one runtime::VolumeAtlas block
/// per Lighting::boxes entry, whose 8 corners are the field's blend at the corner with the
/// corner's direction from the box centre as orientation (the runtime's model through the same
/// kd-tree). Cached: update() evaluates only the boxes set_box changed since, or all of them
/// after reset() or a switch of the occlusion feature. With Lighting::blocks given (a World's
/// atlas) it evaluates nothing and holds those blocks, set_block replacing one.
class ObjectAtlas {
 public:
  /// Every box dirty. `field` must outlive the atlas (or the next reset).
  void reset(const Lighting& lighting, const ProbeField& field);
  /// kInvalidArgument for an unknown index or a degenerate box; marks it dirty only if it changed.
  Result<void> set_box(std::size_t index, const AtlasBox& box);
  /// Given blocks only: replaces block `index` (kInvalidArgument otherwise or out of range).
  Result<void> set_block(std::size_t index, const AtlasBlock& block);
  /// Evaluates the dirty boxes; returns how many (0 with given blocks). `object_shadow` (with
  /// occlusion): each corner without the object's shadow on its surroundings
  /// (runtime::shadow_surroundings). Switching either evaluates every box again.
  std::size_t update(bool use_occlusion, bool object_shadow = true);
  /// Replaces `out` with the boxes whose block changed since the last call (evaluated or set),
  /// ascending: what a GPU backend uploads. Every box after reset().
  void take_changed(std::vector<std::uint32_t>& out);
  AtlasBlock block(std::size_t index) const;
  const AtlasBox& box(std::size_t index) const { return boxes_[index]; }
  std::size_t size() const { return boxes_.size(); }
  bool given() const { return given_; }

 private:
  const ProbeField* field_ = nullptr;
  std::vector<AtlasBox> boxes_;
  std::vector<runtime::ObjectId> ids_;
  std::vector<std::uint32_t> box_of_block_;  // the VolumeAtlas block of each box, inverted
  std::unique_ptr<runtime::VolumeAtlas> atlas_;
  std::optional<std::pair<bool, bool>> switches_;  // occlusion, object shadow of the last update(); none after reset()
  bool given_ = false;
  std::vector<AtlasBlock> blocks_;      // given blocks, one per box
  std::vector<std::uint32_t> changed_;  // given mode: boxes set since take_changed
  std::vector<std::uint32_t> scratch_;
};

/// Position of p in the box, each coordinate clamped to [0, 1] (0 at -half, 1 at +half).
glm::vec3 box_local(const AtlasBox& box, const glm::vec3& p);
/// Trilinear interpolation of the block at local coordinates t in [0, 1]^3.
codec::Sh3Rgb sample_atlas_block(const AtlasBlock& block, const glm::vec3& t);

}  // namespace overcast::render
