#include <overcast/render/shading_model.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/runtime/lighting.hpp>
#include <overcast/runtime/probe_index.hpp>
#include <overcast/runtime/surroundings.hpp>
#include <overcast/render/constants_shading.hpp>

namespace overcast::render {

const TripleMaskTable& triple_mask_table() {
  // The codec's tensor (closed-form integrals, codec::sh3_triple_product_tensor), restricted to a
  // second factor of bands 0-1: the one tensor the runtime, this backend and the shaders use.
  static const TripleMaskTable table = [] {
    TripleMaskTable t{};
    for (const codec::ShTripleEntry& e : codec::sh3_triple_product_tensor())
      if (e.j < 4) t[e.k][e.i][e.j] = e.value;
    return t;
  }();
  return table;
}

float dering_fraction(float n_dot_d) { return std::clamp(codec::runtime_dering_extraction(n_dot_d), 0.0f, 1.0f); }

glm::vec3 combine_hybrid_lit(const codec::VertexLuminance& v, float cosine, float visibility,
                             const glm::vec3& probe_irradiance) {
  // The codec's combination (its chroma epsilon, negative channels clamped), the directional part
  // scaled by the light's visibility (>= 0, so it commutes with the cosine's clamp).
  return codec::combine_hybrid({v.base, v.directional * visibility}, cosine, probe_irradiance);
}

float lobe_tan_half(const codec::Sh3Rgb& radiance) {
  const float l0 = codec::luminance(radiance.c[0]) / kShY0;
  if (!(l0 > 0.0f)) return kLobeTanFlat;
  const glm::vec3 l1(codec::luminance(radiance.c[1]), codec::luminance(radiance.c[2]), codec::luminance(radiance.c[3]));
  const float rho = std::clamp(glm::length(l1) / kShY1 / l0, 0.0f, 1.0f);
  const float cos_a = 2.0f * rho - 1.0f;  // the cap's mean cosine is (1 + cos a) / 2
  if (cos_a <= 0.0f) return kLobeTanFlat;
  return std::min(std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a)) / cos_a, kLobeTanFlat);
}

IrradianceTerms irradiance_terms(const codec::Sh3Rgb& radiance, const glm::vec3& n,
                                 const Features& features) {
  // With every feature on this is runtime::shade_probe_lit step for step (the codec's
  // extraction, masking and deringing curve); the switches drop steps for comparisons.
  IrradianceTerms t;
  const codec::DominantLight before = codec::sh3_extract_dominant(radiance);
  const codec::Sh3Rgb lit = features.masking ? codec::sh3_mask_hemisphere(radiance, n) : radiance;
  codec::DominantLight light = codec::sh3_extract_dominant(lit);
  t.dominant_dir = codec::sh3_dominant_direction(lit);
  t.n_dot_l = std::max(0.0f, glm::dot(n, t.dominant_dir));
  t.lobe_tan_half = lobe_tan_half(lit);
  codec::Sh3Rgb remainder = radiance;
  if (features.dominant) {
    // No light before masking (a uniform sky): masking alone would invent one along n.
    float extraction = codec::luminance(before.color) > 0.0f ? 1.0f : 0.0f;
    if (features.dering) extraction *= dering_fraction(glm::dot(n, before.direction));
    light.color *= extraction;
    remainder = codec::sh3_remove_light(radiance, light);  // masking only chooses the light
    // A normalized light gives irradiance pi at normal incidence (exit radiance 1 at albedo 1).
    t.dominant_color = codec::kPi * light.color;
  }
  t.ambient = glm::max(codec::sh3_irradiance(remainder, n), glm::vec3(0.0f));
  return t;
}

static_assert(kAtlasTextures == runtime::kGpuTexelPlanes, "shade.comp samples the runtime's GPU texel packing");
static_assert(kProbeNeighborsUsed == runtime::kProbeNeighbors && kProbeOrientationFloor == runtime::kOrientationFloor &&
                  kProbeMinWeightSum == runtime::kMinWeightSum && kStaticLookupFraction == runtime::kStaticLookupFraction,
              "shade.comp's probe weights must be the runtime's");

ProbeField::ProbeField(const ProbeRecords& records) : records_(records), has_records_(true) {
  index_.build(records.positions, 0);
}

runtime::ProbeData ProbeField::data() const {
  runtime::ProbeData d;
  if (!has_records_) return d;
  d.positions = records_.positions;
  d.sh = records_.sh;
  d.occlusion = records_.occlusion;
  d.occlusion_max_distance = records_.occlusion_max_distance;
  d.occlusion_model = records_.occlusion_model;
  return d;
}

codec::Sh3Rgb ProbeField::radiance(const glm::vec3& p, const glm::vec3& n, bool use_occlusion) const {
  // Static geometry: the shader's plain blend, tested farther out (spec/lighting.md 9).
  const runtime::WeightOptions options = runtime::static_lookup_options(p, n, normal_bias(), use_occlusion);
  return radiance_at(runtime::static_lookup_point(p, n, normal_bias()), n, options);
}

codec::Sh3Rgb ProbeField::radiance_at(const glm::vec3& q, const glm::vec3& orientation,
                                      const runtime::WeightOptions& options) const {
  if (empty()) return {};
  runtime::NeighborList neighbors;
  index_.query(q, neighbors);
  const runtime::ProbeData d = data();
  return runtime::blend_probes(
      d, runtime::point_probe_weights(d, neighbors.items(), [&](runtime::NeighborList& wide) { index_.query(q, wide); }, q,
                                      orientation, options));
}

ProbeRecords own_probe_records(std::vector<format::ProbePosition> positions, std::vector<codec::ProbeShRecord> sh,
                               std::vector<codec::OcclusionRecord> occlusion, float occlusion_max_distance) {
  struct Owned {
    std::vector<format::ProbePosition> positions;
    std::vector<codec::ProbeShRecord> sh;
    std::vector<codec::OcclusionRecord> occlusion;
  };
  auto owned = std::make_shared<const Owned>(Owned{std::move(positions), std::move(sh), std::move(occlusion)});
  ProbeRecords r;
  r.positions = owned->positions;
  r.sh = owned->sh;
  r.occlusion = owned->occlusion;
  r.occlusion_max_distance = occlusion_max_distance;
  r.owner = std::move(owned);
  return r;
}

ProbeRecords encode_probes(std::span<const Probe> probes, float occlusion_max_distance) {
  std::vector<format::ProbePosition> positions;
  std::vector<codec::ProbeShRecord> sh;
  std::vector<codec::OcclusionRecord> occlusion;
  bool any_occlusion = false;
  for (const Probe& p : probes) any_occlusion = any_occlusion || p.has_occlusion;
  for (const Probe& p : probes) {
    format::ProbePosition pos;
    for (int a = 0; a < 3; ++a) pos.position[a] = p.position[a];
    pos.flags = format::kProbeValid;
    positions.push_back(pos);
    sh.push_back(codec::encode_probe_sh(p.radiance));
    if (!any_occlusion) continue;
    codec::OcclusionFit fit = p.occlusion;
    if (!p.has_occlusion) fit.depth.fill(occlusion_max_distance);
    occlusion.push_back(codec::encode_occlusion(fit, occlusion_max_distance));
  }
  return own_probe_records(std::move(positions), std::move(sh), std::move(occlusion),
                           any_occlusion ? occlusion_max_distance : 0.0f);
}

runtime::Obb to_obb(const AtlasBox& box) {
  runtime::Obb o;
  o.center = box.center;
  for (int a = 0; a < 3; ++a) o.axis[a] = box.axes[static_cast<std::size_t>(a)];
  o.half_extents = box.half_extent;
  return o;
}

void ObjectAtlas::reset(const Lighting& lighting, const ProbeField& field) {
  field_ = &field;
  boxes_ = lighting.boxes;
  given_ = !lighting.blocks.empty();
  blocks_ = lighting.blocks;
  ids_.clear();
  box_of_block_.clear();
  changed_.clear();
  switches_.reset();
  if (given_) {
    atlas_.reset();
    for (std::uint32_t b = 0; b < boxes_.size(); ++b) changed_.push_back(b);
    return;
  }
  atlas_ = std::make_unique<runtime::VolumeAtlas>(static_cast<std::uint32_t>(std::max<std::size_t>(boxes_.size(), 1)));
  box_of_block_.assign(std::max<std::size_t>(boxes_.size(), 1), 0);
  for (std::uint32_t b = 0; b < boxes_.size(); ++b) {
    auto id = atlas_->add_object(to_obb(boxes_[b]));
    ids_.push_back(id ? *id : 0);  // capacity is the box count: never full
    const std::int64_t blk = atlas_->block_of(ids_.back());
    if (blk >= 0) box_of_block_[static_cast<std::size_t>(blk)] = b;
  }
}

Result<void> ObjectAtlas::set_box(std::size_t index, const AtlasBox& box) {
  if (index >= boxes_.size() || (!atlas_ && !given_))
    return Error{ErrorCode::kInvalidArgument, "atlas box " + std::to_string(index) + " does not exist"};
  if (auto ok = validate_atlas_box(box, index); !ok) return ok;
  boxes_[index] = box;
  if (given_) return {};  // the caller's block follows the box
  if (auto ok = atlas_->set_box(ids_[index], to_obb(box)); !ok) return Error{ErrorCode::kInvalidArgument, ok.error().message};
  return {};
}

Result<void> ObjectAtlas::set_block(std::size_t index, const AtlasBlock& block) {
  if (!given_ || index >= blocks_.size())
    return Error{ErrorCode::kInvalidArgument, "atlas block " + std::to_string(index) + " is not a given block"};
  blocks_[index] = block;
  changed_.push_back(static_cast<std::uint32_t>(index));
  return {};
}

std::size_t ObjectAtlas::update(bool use_occlusion, bool object_shadow) {
  if (!atlas_) return 0;
  // Switching occlusion or the shadow changes every corner (after reset every box is dirty already).
  const std::pair<bool, bool> switches{use_occlusion, object_shadow};
  if (switches_ && *switches_ != switches) atlas_->mark_all_dirty();
  switches_ = switches;
  const ProbeField* field = field_;
  const runtime::WeightOptions options(use_occlusion);
  const float bias = field->normal_bias();
  return atlas_->update([field, options, object_shadow, bias](const glm::vec3& corner, const glm::vec3& outward,
                                                              const runtime::Obb& box, codec::Sh3Rgb& out) {
    runtime::NeighborList near;  // a corner, as World::update_objects evaluates it
    field->index().query(corner, near);
    out = runtime::corner_radiance(field->data(), near.items(), corner, outward, box, options, object_shadow, bias,
                                   [&](runtime::NeighborList& wide) { field->index().query(corner, wide); });
    return true;
  });
}

void ObjectAtlas::take_changed(std::vector<std::uint32_t>& out) {
  out.clear();
  if (given_) {
    out.swap(changed_);
  } else if (atlas_) {
    atlas_->take_changed_blocks(scratch_);
    for (std::uint32_t blk : scratch_)
      if (blk < box_of_block_.size() && blk < boxes_.size()) out.push_back(box_of_block_[blk]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

AtlasBlock ObjectAtlas::block(std::size_t index) const {
  AtlasBlock b{};
  if (given_) return index < blocks_.size() ? blocks_[index] : b;
  if (!atlas_ || index >= ids_.size()) return b;
  const std::int64_t blk = atlas_->block_of(ids_[index]);
  if (blk < 0) return b;
  const auto texels = atlas_->texels();
  for (int k = 0; k < 8; ++k) b[static_cast<std::size_t>(k)] = texels[atlas_->texel_index(static_cast<std::uint32_t>(blk), k)];
  return b;
}

glm::vec3 box_local(const AtlasBox& box, const glm::vec3& p) {
  const glm::vec3 v = p - box.center;
  glm::vec3 t;
  for (int a = 0; a < 3; ++a) t[a] = std::clamp(0.5f + 0.5f * glm::dot(v, box.axes[static_cast<std::size_t>(a)]) / box.half_extent[a], 0.0f, 1.0f);
  return t;
}

codec::Sh3Rgb sample_atlas_block(const AtlasBlock& block, const glm::vec3& t) {
  codec::Sh3Rgb out;
  for (int c = 0; c < 8; ++c) {
    const float w = ((c & 1) ? t.x : 1.0f - t.x) * ((c & 2) ? t.y : 1.0f - t.y) * ((c & 4) ? t.z : 1.0f - t.z);
    for (std::size_t i = 0; i < 9; ++i) out.c[i] += w * block[static_cast<std::size_t>(c)].c[i];
  }
  return out;
}

}  // namespace overcast::render
