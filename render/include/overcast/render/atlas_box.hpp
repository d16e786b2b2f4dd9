// The box a dynamic object's volumetric lighting lives in (one 2x2x2 atlas block), and the box
// of a mesh in its node's frame.
#pragma once

#include <array>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <overcast/runtime/atlas.hpp>

namespace overcast::render {

/// An object-oriented box carrying one 2x2x2 block of the volumetric atlas: the lighting is
/// interpolated from the probes at its 8 corners and trilinearly in between (spec/lighting.md 11).
struct AtlasBox {
  glm::vec3 center{0.0f};
  std::array<glm::vec3, 3> axes{glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)};  ///< orthonormal
  glm::vec3 half_extent{1.0f};  ///< metres along each axis, > 0
};

/// The box of `positions` (world space) in the frame of a node's world transform: its axes are
/// the transform's columns made orthonormal (Gram-Schmidt, x first; world axes replace a
/// degenerate one), its extent the positions' extent along them, so a rotated object gets a box
/// turned with it that holds every vertex. Each half extent is at least `min_half` metres.
/// An identity (or pure translation / scale) transform gives the axis-aligned bounds.
AtlasBox oriented_box(std::span<const glm::vec3> positions, const glm::mat4& node_to_world, float min_half = 0.05f);

/// The same box as the runtime's object box (runtime::World::add_object / set_object_box).
runtime::Obb to_obb(const AtlasBox& box);

}  // namespace overcast::render
