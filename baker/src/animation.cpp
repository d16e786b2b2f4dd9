#include <overcast/baker/animation.hpp>

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

namespace overcast::baker {

namespace {

glm::dquat as_quat(const glm::dvec4& v) { return glm::dquat(v.w, v.x, v.y, v.z); }
glm::dvec4 as_vec(const glm::dquat& q) { return {q.x, q.y, q.z, q.w}; }

glm::dmat4 trs(const glm::dvec3& t, const glm::dquat& q, const glm::dvec3& s) {
  return glm::translate(glm::dmat4(1.0), t) * glm::mat4_cast(q) * glm::scale(glm::dmat4(1.0), s);
}

glm::dmat4 rest_local(const SceneNode& n) { return n.has_matrix ? n.matrix : trs(n.translation, n.rotation, n.scale); }

glm::dvec4 unit_rotation(glm::dvec4 v) {
  const double len = glm::length(v);
  return len > 0.0 && std::isfinite(len) ? v / len : glm::dvec4(0.0, 0.0, 0.0, 1.0);
}

}  // namespace

glm::dvec4 sample_channel(const AnimationChannel& ch, double t) {
  const std::vector<double>& times = ch.times;
  const bool cubic = ch.interpolation == Interpolation::kCubicSpline;
  const bool rotation = ch.path == AnimationPath::kRotation;
  const auto value = [&](std::size_t k) { return ch.values[cubic ? 3 * k + 1 : k]; };
  const auto finish = [&](glm::dvec4 v) { return rotation ? unit_rotation(v) : v; };
  // A channel built in code with too few values (the loader never makes one) holds still.
  if (times.empty() || ch.values.size() < times.size() * (cubic ? 3 : 1)) {
    return rotation ? glm::dvec4(0.0, 0.0, 0.0, 1.0) : glm::dvec4(0.0);
  }
  if (!(t > times.front())) return finish(value(0));  // before the first key, or NaN
  if (t >= times.back()) return finish(value(times.size() - 1));
  // The key k with times[k] <= t < times[k + 1].
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  const double td = times[k + 1] - times[k];
  const double s = (t - times[k]) / td;
  switch (ch.interpolation) {
    case Interpolation::kStep:
      return finish(value(k));
    case Interpolation::kLinear:
      if (rotation) {
        glm::dquat a = as_quat(unit_rotation(value(k))), b = as_quat(unit_rotation(value(k + 1)));
        if (glm::dot(a, b) < 0.0) b = -b;  // the shortest way round
        return unit_rotation(as_vec(glm::slerp(a, b, s)));
      }
      return value(k) + s * (value(k + 1) - value(k));
    case Interpolation::kCubicSpline: {
      const double s2 = s * s, s3 = s2 * s;
      const glm::dvec4 vk = ch.values[3 * k + 1], bk = ch.values[3 * k + 2];      // value, out-tangent
      const glm::dvec4 vk1 = ch.values[3 * (k + 1) + 1], ak1 = ch.values[3 * (k + 1)];  // value, in-tangent
      return finish((2 * s3 - 3 * s2 + 1) * vk + (s3 - 2 * s2 + s) * td * bk + (-2 * s3 + 3 * s2) * vk1 +
                    (s3 - s2) * td * ak1);
    }
  }
  return finish(value(k));
}

glm::dmat4 SceneAnimation::local(std::uint32_t node, double t) const {
  if (node >= nodes.size()) return glm::dmat4(1.0);
  const SceneNode& n = nodes[node];
  if (n.has_matrix) return n.matrix;
  glm::dvec3 tr = n.translation, sc = n.scale;
  glm::dquat q = n.rotation;
  for (const AnimationChannel& ch : channels) {
    const std::size_t per_key = ch.interpolation == Interpolation::kCubicSpline ? 3 : 1;
    if (ch.node != node || ch.times.empty() || ch.values.size() < ch.times.size() * per_key) continue;  // malformed: still
    const glm::dvec4 v = sample_channel(ch, t);
    switch (ch.path) {
      case AnimationPath::kTranslation: tr = glm::dvec3(v); break;
      case AnimationPath::kRotation: q = as_quat(v); break;
      case AnimationPath::kScale: sc = glm::dvec3(v); break;
    }
  }
  return trs(tr, q, sc);
}

glm::dmat4 SceneAnimation::world(std::uint32_t node, double t) const {
  glm::dmat4 m(1.0);
  // Child to root; the loader refused cycles and hierarchies deeper than 256.
  for (int n = static_cast<int>(node), depth = 0; n >= 0 && static_cast<std::size_t>(n) < nodes.size() && depth <= 256;
       n = nodes[static_cast<std::size_t>(n)].parent, ++depth) {
    m = local(static_cast<std::uint32_t>(n), t) * m;
  }
  return m;
}

glm::dmat4 SceneAnimation::motion(std::uint32_t node, double t) const {
  glm::dmat4 rest(1.0);
  for (int n = static_cast<int>(node), depth = 0; n >= 0 && static_cast<std::size_t>(n) < nodes.size() && depth <= 256;
       n = nodes[static_cast<std::size_t>(n)].parent, ++depth) {
    rest = rest_local(nodes[static_cast<std::size_t>(n)]) * rest;
  }
  return world(node, t) * glm::inverse(rest);
}

}  // namespace overcast::baker
