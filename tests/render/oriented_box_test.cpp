// render::oriented_box: the atlas box of a dynamic object in its node's frame (issue 10: boxes
// were world AABBs). Checked against the box the object was built from, and by brute force
// (every vertex inside, no smaller box in that frame).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <overcast/render/renderer.hpp>

namespace overcast::render {
namespace {

std::vector<glm::vec3> cube_corners(const glm::mat4& m, glm::vec3 lo, glm::vec3 hi) {
  std::vector<glm::vec3> out;
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 c((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
    out.push_back(glm::vec3(m * glm::vec4(c, 1.0f)));
  }
  return out;
}

bool inside(const AtlasBox& b, const glm::vec3& p, float eps) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(glm::dot(p - b.center, b.axes[k])) > b.half_extent[k] + eps) return false;
  return true;
}

// A 2 x 1 x 0.5 m crate turned 30 degrees about y and tilted 20 about x, scaled, moved: its box
// is the crate itself (half extents scale x size / 2, axes the rotation's columns), half the
// volume of the world AABB or less.
TEST(OrientedBox, RotatedObjectGetsItsOwnBox) {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(5, 1, -2));
  m = glm::rotate(m, glm::radians(30.0f), glm::vec3(0, 1, 0));
  m = glm::rotate(m, glm::radians(20.0f), glm::vec3(1, 0, 0));
  m = glm::scale(m, glm::vec3(2.0f, 1.0f, 0.5f));
  const auto pts = cube_corners(m, glm::vec3(-0.5f), glm::vec3(0.5f));
  const AtlasBox b = oriented_box(pts, m);
  EXPECT_NEAR(glm::length(b.center - glm::vec3(5, 1, -2)), 0.0f, 1e-5f);
  EXPECT_NEAR(b.half_extent.x, 1.0f, 1e-5f);
  EXPECT_NEAR(b.half_extent.y, 0.5f, 1e-5f);
  EXPECT_NEAR(b.half_extent.z, 0.25f, 1e-5f);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(glm::dot(b.axes[k], glm::normalize(glm::vec3(m[k]))), 1.0f, 1e-6f) << k;
    for (int j = 0; j < k; ++j) EXPECT_NEAR(glm::dot(b.axes[k], b.axes[j]), 0.0f, 1e-6f);
  }
  for (const auto& p : pts) EXPECT_TRUE(inside(b, p, 1e-5f));
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& p : pts) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const glm::vec3 e = hi - lo;
  const float aabb = e.x * e.y * e.z, obb = 8.0f * b.half_extent.x * b.half_extent.y * b.half_extent.z;
  EXPECT_LT(obb, 0.5f * aabb);
}

// Identity: the axis-aligned bounds. Sheared and degenerate frames still hold every vertex, and
// each face of the box touches one (tight along its axes); thin objects get min_half.
TEST(OrientedBox, AnyFrameHoldsEveryVertexTightly) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  std::vector<glm::vec3> pts(50);
  for (auto& p : pts) p = {u(rng), 0.5f * u(rng), 0.25f * u(rng)};
  glm::mat4 shear(1.0f);
  shear[1] = glm::vec4(0.7f, 1.0f, 0.0f, 0.0f);
  glm::mat4 flat(1.0f);
  flat[2] = glm::vec4(0.0f);  // zero scale along z
  glm::mat4 dependent(1.0f);
  dependent[1] = dependent[0];  // two equal columns
  for (const glm::mat4& m : {glm::mat4(1.0f), shear, flat, dependent}) {
    const AtlasBox b = oriented_box(pts, m);
    for (const auto& p : pts) ASSERT_TRUE(inside(b, p, 1e-4f));
    for (int k = 0; k < 3; ++k) {
      float best_lo = 1e30f, best_hi = 1e30f;
      for (const auto& p : pts) {
        const float t = glm::dot(p - b.center, b.axes[k]);
        best_lo = std::min(best_lo, t + b.half_extent[k]);
        best_hi = std::min(best_hi, b.half_extent[k] - t);
      }
      EXPECT_NEAR(best_lo, 0.0f, 1e-4f) << k;
      EXPECT_NEAR(best_hi, 0.0f, 1e-4f) << k;
      EXPECT_NEAR(glm::length(b.axes[k]), 1.0f, 1e-6f);
    }
  }
  const AtlasBox id = oriented_box(pts, glm::mat4(1.0f));
  EXPECT_EQ(id.axes[0], glm::vec3(1, 0, 0));
  EXPECT_EQ(id.axes[1], glm::vec3(0, 1, 0));
  const std::vector<glm::vec3> plane = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}};
  EXPECT_FLOAT_EQ(oriented_box(plane, glm::mat4(1.0f), 0.05f).half_extent.y, 0.05f);
  EXPECT_TRUE(validate_atlas_box(oriented_box(plane, flat), 0).ok());
}

}  // namespace
}  // namespace overcast::render
