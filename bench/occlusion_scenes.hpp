// Synthetic probes for the occlusion benchmarks (bench_occlusion, bench_occlusion_record):
// analytic closest-hit distances inside boxes and above ground (and the thread CPU clock of
// bench_common.hpp).
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <glm/glm.hpp>

#include <overcast/codec/spherical_fibonacci.hpp>

#include "bench_common.hpp"

// Synthetic probe environments: analytic closest-hit distances inside boxes and above ground.
namespace scenes {

enum class Kind { kRoom, kNearWall, kCorridor, kOpenGround };
inline const char* kind_name(Kind k) {
  switch (k) {
    case Kind::kRoom: return "room";
    case Kind::kNearWall: return "near wall";
    case Kind::kCorridor: return "corridor";
    case Kind::kOpenGround: return "open sky + ground";
  }
  return "?";
}

struct Probe {
  std::vector<glm::vec3> dirs;
  std::vector<float> dist;
  // Geometry, for evaluating the true distance in any direction.
  bool box = true;
  glm::mat3 rot{1.0f};   // world = rot * local
  glm::vec3 lo{0}, hi{0};  // box in local coordinates, probe at the origin
  float ground = 0.0f;     // open: plane y = -ground
  float max_distance = 30.0f;
  float trace(const glm::vec3& d) const {
    float t = max_distance;
    if (box) {
      const glm::vec3 l = glm::transpose(rot) * d;
      for (int k = 0; k < 3; ++k) {
        if (l[k] > 1e-9f) t = std::min(t, hi[k] / l[k]);
        if (l[k] < -1e-9f) t = std::min(t, lo[k] / l[k]);
      }
    } else if (d.y < -1e-9f) {
      t = std::min(t, ground / -d.y);
    }
    return t;
  }
};

inline glm::mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<float> g;
  glm::vec4 q(g(rng), g(rng), g(rng), g(rng));
  q = glm::normalize(q);
  const float w = q.x, x = q.y, y = q.z, z = q.w;
  return glm::mat3(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y),
                   2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x),
                   2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y));
}

inline glm::mat3 yaw(float a) {
  const float c = std::cos(a), s = std::sin(a);
  return glm::mat3(c, 0, -s, 0, 1, 0, s, 0, c);
}

inline Probe make_probe(Kind kind, std::mt19937_64& rng, int rays = 256, float max_distance = 30.0f) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Probe p;
  p.max_distance = max_distance;
  const float a = 6.2831853f * u(rng);
  p.rot = yaw(a);  // rooms stand upright at any yaw
  switch (kind) {
    case Kind::kRoom:
    case Kind::kNearWall: {
      const glm::vec3 size(2.0f + 18.0f * u(rng), 2.4f + 3.6f * u(rng), 2.0f + 18.0f * u(rng));
      glm::vec3 pos(0.2f + (size.x - 0.4f) * u(rng), 0.2f + (size.y - 0.4f) * u(rng),
                    0.2f + (size.z - 0.4f) * u(rng));
      if (kind == Kind::kNearWall) {
        const int axis = static_cast<int>(u(rng) * 3.0f) % 3;
        const float gap = 0.1f + 0.4f * u(rng);
        pos[axis] = u(rng) < 0.5f ? gap : size[axis] - gap;
      }
      p.lo = -pos;
      p.hi = size - pos;
      break;
    }
    case Kind::kCorridor: {
      const float w = 1.0f + 1.0f * u(rng), h = 2.4f + 0.6f * u(rng), len = 60.0f;
      const glm::vec3 pos(0.15f + (w - 0.3f) * u(rng), 0.3f + (h - 0.6f) * u(rng), len * u(rng));
      p.lo = -pos;
      p.hi = glm::vec3(w, h, len) - pos;
      break;
    }
    case Kind::kOpenGround:
      p.box = false;
      p.ground = 0.2f + 2.8f * u(rng);
      break;
  }
  const glm::mat3 ray_rot = random_rotation(rng);
  for (int i = 0; i < rays; ++i) {
    const glm::vec3 d = ray_rot * overcast::codec::sf_direction(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(rays));
    p.dirs.push_back(glm::normalize(d));
    p.dist.push_back(p.trace(p.dirs.back()));
  }
  return p;
}

}  // namespace scenes

namespace scenes {

using overcast::bench::thread_seconds;

inline constexpr Kind kKinds[] = {Kind::kRoom, Kind::kNearWall, Kind::kCorridor, Kind::kOpenGround};

inline std::vector<scenes::Probe> make_probes(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<scenes::Probe> out;
  for (int i = 0; i < count; ++i) out.push_back(scenes::make_probe(kKinds[i % 4], rng));
  return out;
}

}  // namespace scenes
