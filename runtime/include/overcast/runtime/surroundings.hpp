// An object's shadow on its surroundings, as the object itself sees them (spec/lighting.md 11).
// The probes were baked without dynamic objects, so the floor beside a crate holds the light the
// crate blocks from it; what the crate's faces see of that floor is then too bright. At each
// atlas corner the light arriving from surfaces nearby is scaled by the part of their own light
// that does not pass through the object's box: the surfaces are placed by the corner's probes'
// occlusion records, their light is a static lookup there.
#pragma once

#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/runtime/atlas.hpp>
#include <overcast/runtime/lighting.hpp>
#include <overcast/runtime/probe_index.hpp>

namespace overcast::runtime {

/// Directions of the quadratures below, spherical Fibonacci sets (deterministic, the same on every
/// platform): per corner over the sphere, and per surface point over the sphere (its hemisphere
/// used) for what the box covers of it.
inline constexpr std::uint32_t kSurroundingsDirections = 64;
inline constexpr std::uint32_t kSurroundingsSurfaceDirections = 256;
/// Surfaces of which the box's bounding sphere covers less than this cosine-weighted share,
/// (r / d)^2, are left alone (their 1 - f is within 1% of 1): what keeps the cost near the object.
inline constexpr float kSurroundingsNegligible = 0.01f;
/// What the object reflects where it blocks a surface's light, as a fraction of the light it
/// receives there, unless the caller knows better: a mid-grey guess (the World and the renderers
/// do not know the object's material).
inline constexpr float kSurroundingsObjectAlbedo = 0.5f;

/// `radiance` (the corner's blend: weights `weights` of the neighbours `neighbors`, a
/// NeighborList's items) with the object's shadow on its surroundings taken out. For each
/// direction u of a spherical Fibonacci set that leaves the box at `corner`:
///  - the surface hit along u: each weighted probe's hit along u (its position plus
///    occlusion_depth(u)) projected onto the corner's ray, weighted; a probe whose depth along u
///    is >= 0.95 max_distance sees the sky that way and gives none, and under half of the weight
///    hitting there is no surface; the normal is the face of the heaviest hitting probe's cube
///    that u meets, turned back along u;
///  - surfaces with |half_extents|^2 < kSurroundingsNegligible d^2 (d from the box centre) are
///    left alone;
///  - at the point, its light as a static lookup takes it (static_lookup_point with
///    `static_bias`, the plain blend of `neighbors` there), and f = detail::light_through_box;
///  - the radiance arriving along u is scaled by 1 - f.
/// The removed radiance is projected back onto SH3 and subtracted. Without occlusion records (or
/// with weights of no probe) `radiance` is returned as is. Deterministic; no allocation.
codec::Sh3Rgb shadow_surroundings(const ProbeData& probes, std::span<const ProbeNeighbor> neighbors,
                                  const ProbeWeights& weights, float static_bias, const Obb& box,
                                  const glm::vec3& corner, const codec::Sh3Rgb& radiance,
                                  float object_albedo = kSurroundingsObjectAlbedo);

/// One atlas corner, as World::update_objects and the renderers' atlas evaluate it (spec/lighting.md
/// 11, 11.1): the blend of `neighbors` (the corner's nearest probes) at the corner, oriented
/// along `outward` and tested from the box centre (point_probe_weights: when every near probe
/// is hidden, the visible ones among the kProbeWideQuery nearest that `wide` gives), then, with
/// options.occlusion and `object_shadow`, shadow_surroundings of it. Zero when `neighbors` is empty.
codec::Sh3Rgb corner_radiance(const ProbeData& probes, std::span<const ProbeNeighbor> neighbors, const glm::vec3& corner,
                              const glm::vec3& outward, const Obb& box, WeightOptions options, bool object_shadow,
                              float static_bias, const WideQuery& wide = {});

namespace detail {
/// The fraction, per channel in [0, 1], of the irradiance at surface point p (unit normal n,
/// radiance SH3 `there`) that arrives through the box: the cosine-weighted radiance of the
/// directions whose ray from p meets the box, less what the box reflects back along them
/// (object_albedo x irradiance(object, -v) / pi, `object` the radiance at the box), over the
/// light of the whole hemisphere; both cosine weighted, with the radiance clamped to >= 0, by one
/// quadrature over kSurroundingsSurfaceDirections directions.
glm::vec3 light_through_box(const Obb& box, const glm::vec3& p, const glm::vec3& n, const codec::Sh3Rgb& there,
                            const codec::Sh3Rgb& object, float object_albedo);
}  // namespace detail

}  // namespace overcast::runtime
