// The glTF scene graph and its node animations, as plain data the loader reads once
// (baker::Scene::animation), and their evaluation at a time: what moves a dynamic node's meshes
// (spec/lighting.md 13). glTF 2.0 sampling rules: keyframe times strictly increasing, a time
// before the first key or after the last clamps to it, STEP / LINEAR (rotations by shortest-path
// slerp) / CUBICSPLINE (Hermite over in-tangent, value, out-tangent triples).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace overcast::baker {

/// One node of the file: its parent and its rest transform (TRS, or the matrix it was given; glTF
/// never animates a node given by a matrix).
struct SceneNode {
  int parent = -1;  ///< -1 for a root (or a node outside the default scene)
  glm::dvec3 translation{0.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  ///< unit (w, x, y, z)
  glm::dvec3 scale{1.0};
  bool has_matrix = false;
  glm::dmat4 matrix{1.0};
};

enum class AnimationPath : std::uint8_t { kTranslation, kRotation, kScale };
enum class Interpolation : std::uint8_t { kStep, kLinear, kCubicSpline };

/// One channel: a node's translation, rotation or scale over time.
struct AnimationChannel {
  std::uint32_t node = 0;
  AnimationPath path = AnimationPath::kTranslation;
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<double> times;  ///< seconds, strictly increasing, finite, at least one
  /// Per key: xyz (w unused) for translation and scale, a quaternion (x, y, z, w) for rotation;
  /// CUBICSPLINE holds 3 per key: in-tangent, value, out-tangent.
  std::vector<glm::dvec4> values;
};

struct SceneAnimation {
  std::vector<SceneNode> nodes;  ///< every node of the file, in file order
  std::vector<AnimationChannel> channels;  ///< every T/R/S channel of every animation
  /// The last keyframe time over all channels (0 without channels): a player loops over it.
  double duration = 0.0;

  /// Node `node`'s local transform at time t (seconds): its rest TRS with the channels on it
  /// applied (the last channel wins where two animate the same path; a channel without keys, or
  /// with fewer values than its keys need, is left out).
  glm::dmat4 local(std::uint32_t node, double t) const;
  /// Node `node`'s world transform at time t: the locals of it and its ancestors.
  glm::dmat4 world(std::uint32_t node, double t) const;
  /// What moves geometry placed at rest (no channel applied) under node `node` to where it is at
  /// time t: world(node, t) x inverse(rest world). Identity for a node no channel moves.
  glm::dmat4 motion(std::uint32_t node, double t) const;
  bool empty() const { return channels.empty(); }
};

/// One channel's value at time t (see the header comment; rotations come back unit). A channel
/// with no keys or fewer values than its keys need gives the identity's value (0, or no rotation).
glm::dvec4 sample_channel(const AnimationChannel& channel, double t);

}  // namespace overcast::baker
