// Screen-space cone tracing (detail::cone_visibility) against closed forms: a floor with a wall
// of known height, a box on a plane. The oracle is written here, independent of the renderer:
// exact ray casts against the analytic geometry, integrated over the cone's solid angle (uniform
// in directions, stratified in cos(theta) x azimuth), up to the cone's max_distance. The depth
// buffer the cone marches is built from the same exact geometry, one ray per pixel centre, so the
// only approximation measured is the cone's. The contact shadow of a sun is checked through the
// CPU backend against the closed-form shadow polygon of a box (the path-traced reference has no
// sun: `render --backend pathtrace` refuses --sun).
//
// What a screen-space cone cannot do, and the views avoid: see what is off screen or behind the
// first depth layer. The cameras see the faces the cones cross and the marches stay on screen;
// the sun test leaves out floor pixels whose sun ray the box hides from the camera. The
// thickness heuristic (ConeParams::thickness: a sample counts as inside an occluder only that far
// behind the visible surface) is not exercised: every occluder here is met at its visible face.
//
// Measured limits of the estimator (kept as the tolerances below, with the reasons):
//  - It marches point samples along its axis (for the dominant light's wide cones each step also
//    samples 2 more points of the cross-section, kConeTapOffset of the radius off the axis across
//    the surface, and takes their mean; the cone's visibility is the least of its steps'),
//    cone.steps of them spaced dt = (max_distance -
//    kConeStartDistance) / steps (0.124 m at the defaults). An occluder edge is seen only when a
//    sample lands inside the occluder, so a shadow boundary may move towards the occluder by up to
//    one step along the axis: the 0.5 crossing along a sweep of distances is within
//    dt cos(elevation) of the truth (plus the 1 cm normal bias and the sweep's spacing).
//  - Each sample's occluded fraction is a linear ramp of the view-depth difference against the
//    cone's radius (then smoothstep), not the disc's true cut: the penumbra's shape is right to
//    ~0.05 for the wide cone, ~0.2 on average for the narrow one (whose radius, 6 cm at 1 m, is
//    smaller than the step).
//  - A cone grazing its own floor (elevation below the half-angle) sees too little of the floor:
//    the view-depth difference of a sample above a floor seen at a grazing angle is larger than
//    its height. Only the unbiased cases are asserted there (no self-occlusion above the horizon).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/trigonometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include <overcast/codec/sh.hpp>
#include <overcast/codec/sh_ops.hpp>
#include <overcast/render/constants_shading.hpp>
#include "frame.hpp"
#include <overcast/render/renderer.hpp>
#include <overcast/render/shading_model.hpp>

namespace overcast::render {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

struct Box {
  glm::dvec3 lo, hi;
};

// The exact world: the plane y = 0 (infinite) and axis-aligned boxes standing on it.
struct World {
  std::vector<Box> boxes;

  // Nearest t >= 0 where o + t d meets the floor or a box (kInf: none). A ray starting on the
  // floor and going down hits it at t = 0.
  double cast(const glm::dvec3& o, const glm::dvec3& d) const {
    double best = (d.y < 0.0 && o.y >= 0.0) ? -o.y / d.y : kInf;
    for (const Box& b : boxes) {
      double t0 = 0.0, t1 = kInf;
      bool miss = false;
      for (int a = 0; a < 3 && !miss; ++a) {
        if (d[a] == 0.0) {
          miss = o[a] < b.lo[a] || o[a] > b.hi[a];
          continue;
        }
        double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        miss = t0 > t1;
      }
      if (!miss) best = std::min(best, t0);
    }
    return best;
  }

  // The oracle: fraction of the solid angle of the cone (axis l, half-angle atan(tan_half)) from p
  // whose rays meet nothing within max_distance. `bands` bands of equal solid angle x twice as many
  // azimuths.
  double cone_fraction(const glm::dvec3& p, const glm::dvec3& l, double tan_half, double max_distance,
                       int bands = 64) const {
    const double cos_a = std::cos(std::atan(tan_half));
    const glm::dvec3 helper = std::abs(l.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 0, 1);
    const glm::dvec3 u = glm::normalize(glm::cross(l, helper)), v = glm::cross(l, u);
    const int azimuths = 2 * bands;
    int open = 0;
    for (int i = 0; i < bands; ++i) {
      const double c = 1.0 - (1.0 - cos_a) * (i + 0.5) / bands, s = std::sqrt(1.0 - c * c);
      for (int j = 0; j < azimuths; ++j) {
        const double phi = 2.0 * kPi * (j + 0.5) / azimuths;
        const glm::dvec3 d = l * c + (u * std::cos(phi) + v * std::sin(phi)) * s;
        open += cast(p, d) > max_distance;
      }
    }
    return static_cast<double>(open) / (bands * azimuths);
  }
};

// A G-buffer depth of the exact world: one ray through each pixel centre of `frame`.
struct ExactDepth {
  std::vector<glm::vec4> position_depth;
  detail::DepthView view;
};

ExactDepth exact_depth(const World& world, const detail::Frame& frame) {
  ExactDepth e;
  e.position_depth.assign(static_cast<std::size_t>(frame.width) * frame.height, glm::vec4(0.0f));
  const glm::dmat4 inv = glm::inverse(glm::dmat4(frame.view_proj));
  const glm::dvec3 eye(frame.eye), fwd(frame.forward);
  for (std::uint32_t y = 0; y < frame.height; ++y)
    for (std::uint32_t x = 0; x < frame.width; ++x) {
      const glm::dvec4 far = inv * glm::dvec4((x + 0.5) / frame.width * 2.0 - 1.0,
                                              (y + 0.5) / frame.height * 2.0 - 1.0, 1.0, 1.0);
      const glm::dvec3 d = glm::normalize(glm::dvec3(far) / far.w - eye);
      const double t = world.cast(eye, d);
      if (t == kInf) continue;
      const glm::dvec3 p = eye + d * t;
      e.position_depth[static_cast<std::size_t>(y) * frame.width + x] =
          glm::vec4(glm::vec3(p), static_cast<float>(glm::dot(p - eye, fwd)));
    }
  e.view = {e.position_depth.data(), frame.width, frame.height};
  return e;
}

detail::Frame frame_of(const glm::vec3& eye, const glm::vec3& target, std::uint32_t w, std::uint32_t h) {
  Camera cam;
  cam.eye = eye;
  cam.target = target;
  cam.fovy_degrees = 60.0f;
  return detail::make_frame(cam, w, h);
}

// Agreement of one sweep of floor points (ordered by distance to the occluder).
struct Sweep {
  std::vector<double> distance, oracle, cone;
  // The floor point p (normal +y) at `d` along the sweep: the exact unoccluded fraction of the
  // cone around l and the screen-space march's.
  void sample(const World& world, const detail::Frame& frame, const ExactDepth& depth,
              const ConeParams& params, const glm::dvec3& p, double d, const glm::dvec3& l,
              double tan_half) {
    distance.push_back(d);
    oracle.push_back(world.cone_fraction(p, l, tan_half, params.max_distance));
    // As the renderers trace them: the dominant light's widths with kConeRays points a step, the
    // direct light's narrow cone along its axis alone.
    const bool across = tan_half > static_cast<double>(params.direct_tan_half_angle);
    cone.push_back(detail::cone_visibility(frame, depth.view, params, glm::vec3(p),
                                           {0.0f, 1.0f, 0.0f}, glm::vec3(l), params.max_distance,
                                           static_cast<float>(tan_half), across));
  }
};

struct Agreement {
  double penumbra_mean = 0.0;  // mean |cone - oracle| where either is in (0.02, 0.98)
  double umbra_max = 0.0;      // max cone where the oracle is 0
  double lit_min = 1.0;        // min cone where the oracle is 1
  std::size_t penumbra = 0;
};

// umbra_max is taken over the points before `umbra_end`, lit_min over those past `lit_begin`
// (distances; the boundary's allowed shift either side of the true one), both where the oracle
// is exactly 0 or 1.
Agreement agreement(const Sweep& s, double umbra_end, double lit_begin) {
  Agreement a;
  double sum = 0.0;
  for (std::size_t i = 0; i < s.oracle.size(); ++i) {
    const double o = s.oracle[i], c = s.cone[i];
    if (o == 0.0 && s.distance[i] < umbra_end) a.umbra_max = std::max(a.umbra_max, c);
    if (o == 1.0 && s.distance[i] > lit_begin) a.lit_min = std::min(a.lit_min, c);
    if ((o > 0.02 && o < 0.98) || (c > 0.02 && c < 0.98)) {
      sum += std::abs(c - o);
      ++a.penumbra;
    }
  }
  if (a.penumbra) a.penumbra_mean = sum / static_cast<double>(a.penumbra);
  return a;
}

// First distance of the sweep where the visibility reaches 0.5 (linear between samples), moving
// away from the occluder; NaN when it never does.
double half_crossing(const std::vector<double>& distance, const std::vector<double>& vis) {
  for (std::size_t i = 0; i < vis.size(); ++i) {
    if (vis[i] < 0.5) continue;
    if (i == 0) return distance[0];
    const double f = (0.5 - vis[i - 1]) / (vis[i] - vis[i - 1]);
    return distance[i - 1] + f * (distance[i] - distance[i - 1]);
  }
  return std::nan("");
}

// Where the oracle and the march reach 0.5 along a sweep, and their agreement either side of
// the true boundary: a sample is fully occluded only a cone radius behind the occluder's edge, so
// the umbra is taken from two allowed shifts before it, the lit side from one shift past it.
struct Boundary {
  double x_oracle = 0.0, x_cone = 0.0;
  Agreement a;
};
Boundary boundary(const Sweep& s, double shift) {
  Boundary b;
  b.x_oracle = half_crossing(s.distance, s.oracle);
  b.x_cone = half_crossing(s.distance, s.cone);
  b.a = agreement(s, b.x_oracle - 2.0 * shift, b.x_oracle + shift);
  return b;
}

// One line of the table the sweeps print (`what`: the occluder, `param`: what the loop varies).
void print_sweep(const char* what, double tan_half, const char* param, double value,
                 const Boundary& b, double shift) {
  std::printf(
      "%-5s tan %.2f %s %2.0f: penumbra %3zu pts, mean |err| %.3f; umbra max %.3f; lit min %.3f; "
      "0.5 at %.3f m (oracle %.3f m, allowed shift %.3f m)\n",
      what, tan_half, param, value, b.a.penumbra, b.a.penumbra_mean, b.a.umbra_max, b.a.lit_min,
      b.x_cone, b.x_oracle, shift);
}

// --- A wall of height H beside the floor -----------------------------------------------------

// Wall x in [-10, 10], y in [0, H], z in [0, 0.3]; floor points at z = -d (d = distance to the
// wall), cones towards the wall in the y-z plane at elevation e. The camera stands in front,
// above the wall's top, and sees the floor, the wall's face and its top: every sample of every
// cone is on screen and the first surface it passes is the one it meets.
TEST(ConeVisibility, WallBesideAFloorMatchesTheConesUnoccludedFraction) {
  constexpr double kH = 0.6;
  World world;
  world.boxes.push_back({{-10.0, 0.0, 0.0}, {10.0, kH, 0.3}});
  const detail::Frame frame = frame_of({0.0f, 2.5f, -4.0f}, {0.0f, 0.3f, 0.0f}, 320, 240);
  const ExactDepth depth = exact_depth(world, frame);
  const ConeParams cone;  // the renderer's defaults: 16 steps over 2 m, thickness 0.5 m
  const double dt = (cone.max_distance - kConeStartDistance) / cone.steps;
  for (const double tan_half : {static_cast<double>(cone.direct_tan_half_angle), 0.2,
                                static_cast<double>(cone.dominant_tan_half_angle),
                                static_cast<double>(cone.dominant_max_tan_half_angle)}) {
    for (const double e_deg : {25.0, 35.0, 45.0, 55.0}) {
      if (std::atan(tan_half) >= glm::radians(e_deg)) continue;  // grazing its own floor (header)
      const double e = glm::radians(e_deg);
      const glm::dvec3 l(0.0, std::sin(e), std::cos(e));
      Sweep s;
      // Up to where the wall is two steps before the end of the march (an occluder at
      // max_distance is cut off differently by the oracle, along its rays, and by the march).
      for (int k = 1; 0.01 * k / std::cos(e) <= cone.max_distance - 2.0 * dt; ++k) {
        const double d = 0.01 * k;
        s.sample(world, frame, depth, cone, {0.3, 0.0, -d}, d, l, tan_half);
      }
      // The boundary may move by one axis step (see the header), the normal bias and the sweep's spacing.
      const double shift = dt * std::cos(e) + kConeNormalBias / std::tan(e) + 0.01;
      const Boundary b = boundary(s, shift);
      ASSERT_FALSE(std::isnan(b.x_oracle));
      ASSERT_FALSE(std::isnan(b.x_cone));
      print_sweep("wall", tan_half, "elev", e_deg, b, shift);
      const Agreement& a = b.a;
      SCOPED_TRACE(testing::Message() << "tan_half " << tan_half << ", elevation " << e_deg);
      // The shadow's boundary (where half the cone is visible) along the floor.
      EXPECT_NEAR(b.x_cone, b.x_oracle, shift);
      // Fully lit points (the whole cone passes over the wall) must be exactly lit: nothing of
      // the floor or of the wall's top may occlude a cone that clears them.
      EXPECT_GE(a.lit_min, 0.99);
      // Well inside the wall's shadow the cone is dark; a wide cone (radius above the step) keeps
      // a few percent from the ramps of the samples that pass near the top edge. (The points
      // across the cone lie along the wall's edge: they read it as the axis does.)
      EXPECT_LE(a.umbra_max, tan_half < 0.1 ? 0.02 : 0.06);
      // The penumbra's shape: the linear ramp of each sample (smoothstep, ~0.04 from the disc's
      // true cut) and the straddling samples; a narrow cone's penumbra is mostly the shift above.
      if (tan_half > 0.1) {
        EXPECT_LE(a.penumbra_mean, tan_half > 0.3 ? 0.12 : 0.16);
      }
    }
  }
}


// --- A box on a plane -------------------------------------------------------------------------

// Box x, z in [-0.4, 0.4], y in [0, 0.5]. Floor points 0.3 m in front of its -z face, swept
// sideways across its vertical edge x = 0.4, cones towards +z at 20 degrees (the axis meets the
// face 0.12 m up, well under the top): the cone crosses the box's side edge, seen by a camera in
// front and above. A vertical edge has no depth step along the cone's ramp: samples beside the
// box see the floor far behind (visible), samples in it the box's face (occluded), so the
// penumbra across such an edge is only as wide as the samples' spread in x.
TEST(ConeVisibility, BoxOnAPlaneMatchesTheConesUnoccludedFractionAcrossItsSideEdge) {
  World world;
  world.boxes.push_back({{-0.4, 0.0, -0.4}, {0.4, 0.5, 0.4}});
  const detail::Frame frame = frame_of({0.3f, 2.0f, -2.8f}, {0.3f, 0.2f, 0.0f}, 320, 240);
  const ExactDepth depth = exact_depth(world, frame);
  const ConeParams cone;
  const double e = glm::radians(20.0);
  for (const double tan_half : {static_cast<double>(cone.direct_tan_half_angle),
                                static_cast<double>(cone.dominant_tan_half_angle)}) {
    for (const double yaw_deg : {0.0, 20.0}) {  // towards +z, or turned 20 degrees towards +x
      const double yaw = glm::radians(yaw_deg);
      const glm::dvec3 l(std::sin(yaw) * std::cos(e), std::sin(e), std::cos(yaw) * std::cos(e));
      Sweep s;
      for (int k = 0; k <= 80; ++k) {
        const double x = 0.01 * k;
        s.sample(world, frame, depth, cone, {x, 0.0, -0.7}, x, l, tan_half);
      }
      // Samples step dt along the axis, dt cos(e) sin(yaw) sideways: the edge may be missed by
      // that much; each sample reads one pixel (1.2 cm on the floor by the box here, 1.5 px
      // allowed), and the sweep's spacing.
      const double dt = (cone.max_distance - kConeStartDistance) / cone.steps;
      const double shift = dt * std::cos(e) * std::sin(yaw) + 0.018 + 0.01;
      const Boundary b = boundary(s, shift);
      ASSERT_FALSE(std::isnan(b.x_oracle));
      ASSERT_FALSE(std::isnan(b.x_cone));
      print_sweep("box", tan_half, "yaw", yaw_deg, b, shift);
      SCOPED_TRACE(testing::Message() << "tan_half " << tan_half << ", yaw " << yaw_deg);
      EXPECT_NEAR(b.x_cone, b.x_oracle, shift);
      EXPECT_GE(b.a.lit_min, 0.99);
      // Across a vertical edge the wide cone's points beside its axis see the part of the cone
      // the box leaves free: its penumbra is 0.096 and 0.132 from the disc's cut (0.224 and 0.197
      // with the axis alone, which the box hid or not as a whole). The price: turned 20 degrees,
      // the point beside the box's far edge passes it behind the thickness heuristic's 0.5 m (the
      // box is 0.8 m deep), and the umbra keeps 0.20 (0 with the axis alone).
      EXPECT_LE(b.a.umbra_max, tan_half > 0.1 ? 0.21 : 0.02);
      if (tan_half > 0.1) {
        EXPECT_LE(b.a.penumbra_mean, 0.14);
      }
    }
  }
}

// --- The sun's contact shadow through the CPU backend ------------------------------------------

Mesh box_mesh(const glm::vec3& lo, const glm::vec3& hi) {
  Mesh m;
  const glm::vec3 n[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (int f = 0; f < 6; ++f) {
    const int a = f / 2;  // axis of the face's normal
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    for (int k = 0; k < 4; ++k) {
      glm::vec3 p;
      p[a] = (f % 2) ? hi[a] : lo[a];
      p[b] = (k == 1 || k == 2) ? hi[b] : lo[b];
      p[c] = (k >= 2) ? hi[c] : lo[c];
      m.positions.push_back(p);
      m.normals.push_back(n[f]);
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  m.albedo = glm::vec3(1.0f);
  return m;
}

// A box 0.8 x 0.5 x 0.8 m on a plane under a sun 40 degrees high, no ambient light: a floor pixel
// is sun.y * visibility (albedo 1, irradiance pi). The reference is the sun's closed-form shadow
// (a point on the floor is shadowed when its ray towards the sun meets the box) and, for the
// penumbra, the oracle's unoccluded fraction of the narrow cone (a sun disc of that radius). The
// camera looks from the shadow's side, so the faces the shadow rays cross are on screen.
TEST(ConeVisibility, SunContactShadowOfABoxMatchesTheClosedFormShadow) {
  const glm::vec3 lo(-0.4f, 0.0f, -0.4f), hi(0.4f, 0.5f, 0.4f);
  World world;
  world.boxes.push_back({glm::dvec3(lo), glm::dvec3(hi)});
  Scene scene;
  Mesh floor;
  floor.positions = {{-8, 0, -8}, {8, 0, -8}, {8, 0, 8}, {-8, 0, 8}};
  floor.normals.assign(4, glm::vec3(0, 1, 0));
  floor.indices = {0, 2, 1, 0, 3, 2};
  floor.albedo = glm::vec3(1.0f);
  scene.meshes = {floor, box_mesh(lo, hi)};
  scene.lighting.records = encode_probes(std::vector<Probe>{Probe{}});  // black: no ambient light
  AtlasBox box;
  box.half_extent = glm::vec3(8.0f);
  scene.lighting.boxes = {box};
  const double elev = glm::radians(40.0), azim = glm::radians(30.0);
  const glm::dvec3 sun(std::sin(azim) * std::cos(elev), std::sin(elev), std::cos(azim) * std::cos(elev));
  scene.lighting.direct.kind = DirectLight::Kind::kDirectional;
  scene.lighting.direct.direction = glm::vec3(sun);
  scene.lighting.direct.irradiance = glm::vec3(static_cast<float>(kPi));
  RenderRequest req;
  req.width = 240;
  req.height = 180;
  req.features = *Features::parse("none,cone_direct");
  req.camera.eye = glm::vec3(-sun.x * 3.0, 2.2, -sun.z * 3.0);  // on the shadow's side, above the box
  req.camera.target = {0.0f, 0.0f, 0.0f};
  auto r = make_cpu_renderer();
  ASSERT_TRUE(r->set_scene(scene).ok());
  auto img = r->render(req);
  ASSERT_TRUE(img.ok()) << img.error().message;

  const detail::Frame frame = detail::make_frame(req.camera, req.width, req.height);
  const glm::dmat4 inv = glm::inverse(glm::dmat4(frame.view_proj));
  const glm::dvec3 eye(frame.eye);
  const double tan_half = req.cone.direct_tan_half_angle, max_d = req.cone.max_distance;
  std::size_t hard = 0, cone_dark = 0, both = 0, umbra = 0, lit = 0, penumbra = 0;
  // Rays from the shadow's far edge leave over the box's top at t_far; the boundary may move
  // towards the box by one axis step, full darkness is asserted from two (as for the wall).
  const double dt = (max_d - kConeStartDistance) / req.cone.steps;
  const double t_far = (hi.y - lo.y) / sun.y;
  std::size_t contact = 0;
  double contact_max = 0.0, umbra_max = 0.0, lit_min = 1.0;
  double hard_area = 0.0, cone_area = 0.0, penumbra_err = 0.0;
  glm::dvec2 hard_centroid(0.0), cone_centroid(0.0);
  for (std::uint32_t y = 0; y < req.height; ++y)
    for (std::uint32_t x = 0; x < req.width; ++x) {
      const glm::dvec4 far = inv * glm::dvec4((x + 0.5) / req.width * 2.0 - 1.0, (y + 0.5) / req.height * 2.0 - 1.0,
                                              1.0, 1.0);
      const glm::dvec3 d = glm::normalize(glm::dvec3(far) / far.w - eye);
      const double t = world.cast(eye, d);
      const glm::dvec3 p = eye + d * t;
      if (t == kInf || p.y > 1e-6 || std::abs(p.x) > 7.0 || std::abs(p.z) > 7.0) continue;  // floor pixels only
      // Pixels whose footprint touches the box's base are left out (the rasterizer decides them).
      if (p.x > lo.x - 0.02 && p.x < hi.x + 0.02 && p.z > lo.z - 0.02 && p.z < hi.z + 0.02) continue;
      const double vis = img->rgb(x, y).x / sun.y;
      const double soft = world.cone_fraction(p, sun, tan_half, max_d, 24);
      // Screen space sees only the first layer: where the camera cannot see the sun ray's first
      // max_distance metres (the box hides them), the cone cannot tell whether they are free.
      bool ray_on_screen = true;
      for (int k = 1; k <= 32 && ray_on_screen; ++k) {
        const glm::dvec3 q = p + sun * (max_d * k / 32.0);
        if (world.boxes[0].lo.x <= q.x && q.x <= world.boxes[0].hi.x && q.y <= world.boxes[0].hi.y &&
            world.boxes[0].lo.z <= q.z && q.z <= world.boxes[0].hi.z)
          break;  // inside the box: the ray is blocked there anyway
        ray_on_screen = world.cast(eye, glm::normalize(q - eye)) >= glm::length(q - eye) - 1e-6;
      }
      const double t_box = world.cast(p, sun);
      const bool in_hard = t_box < kInf;
      hard += in_hard;
      cone_dark += vis < 0.5;

      both += in_hard && vis < 0.5;
      hard_area += in_hard;
      cone_area += 1.0 - vis;
      hard_centroid += glm::dvec2(p.x, p.z) * (in_hard ? 1.0 : 0.0);
      cone_centroid += glm::dvec2(p.x, p.z) * (1.0 - vis);
      if (in_hard && t_box < 0.1) {
        ++contact;
        contact_max = std::max(contact_max, vis);
      }
      if (soft == 0.0 && t_box < t_far - 2.0 * dt) {
        ++umbra;
        umbra_max = std::max(umbra_max, vis);
      } else if (soft == 1.0 && ray_on_screen && world.cone_fraction(p, sun, 3.0 * tan_half, max_d, 8) == 1.0) {
        // (Lit: clear of the box by two more cone radii; a sample within a pixel of the box's
        // silhouette reads the box's depth.)
        ++lit;
        lit_min = std::min(lit_min, vis);
      } else if (soft > 0.0 && soft < 1.0) {
        ++penumbra;
        penumbra_err += std::abs(vis - soft);

      }
    }
  ASSERT_GT(hard, 500u) << "the shadow is in view";
  hard_centroid /= hard_area;
  cone_centroid /= cone_area;
  const double iou = static_cast<double>(both) / static_cast<double>(hard + cone_dark - both);
  const double area_ratio = cone_area / hard_area, offset = glm::length(cone_centroid - hard_centroid);
  const double penumbra_mean = penumbra ? penumbra_err / static_cast<double>(penumbra) : 0.0;
  std::printf("sun: shadow %zu px (cone < 0.5: %zu), IoU %.3f; area ratio %.3f; centroid offset %.3f m; contact %zu px "
              "(max %.3f); umbra %zu px (max %.3f); lit %zu px (min %.3f); penumbra %zu px, mean |err| %.3f\n",
              hard, cone_dark, iou, area_ratio, offset, contact, contact_max, umbra, umbra_max, lit, lit_min, penumbra,
              penumbra_mean);
  // Contact: the floor within 10 cm (along the sun) of the box is fully dark.
  EXPECT_GT(contact, 50u);
  EXPECT_LE(contact_max, 0.02);
  // The umbra short of the far edge's allowed shift is dark, the lit floor fully lit.
  EXPECT_LE(umbra_max, 0.02);
  EXPECT_GE(lit_min, 0.99);
  // Extent and position: the shadow may lose a band of one axis step (dt cos(elevation) on the
  // floor, 9.5 cm) along its far edges, 1.6 m of them, about 0.24 of the 0.66 m^2 seen; half of
  // that on average. The darkness-weighted centroid moves towards the box by at most the band.
  EXPECT_GT(area_ratio, 1.0 - 1.6 * dt * std::cos(elev) / 0.66);
  EXPECT_LT(area_ratio, 1.02);
  EXPECT_GT(iou, 0.75);
  EXPECT_LT(offset, dt * std::cos(elev));
  // The penumbra (the sun disc of the narrow cone's radius) is mostly that band: cone and
  // oracle differ there by about a quarter on average (as along the wall, 0.19 to 0.41).
  EXPECT_GT(penumbra, 200u);
  EXPECT_LT(penumbra_mean, 0.35);
}

// The dominant light's lobe (spec/lighting.md 14) against its closed form: a uniform cap of
// half-angle a, projected into SH3 by quadrature over the cap (uniform in cos(theta) x azimuth,
// midpoints), reads back as tan(a); a delta light as 0; a hemisphere or the whole sphere as
// flat. The cone a pixel gets: the lobe's width clamped, the narrow cone for hybrid pixels.
TEST(ConeVisibility, DominantLightLobeIsTheCapItStandsFor) {
  const glm::vec3 axis = glm::normalize(glm::vec3(0.3f, 0.8f, -0.5f));
  const glm::vec3 t1 = glm::normalize(glm::cross(axis, glm::vec3(1, 0, 0)));
  const glm::vec3 t2 = glm::cross(axis, t1);
  const auto cap = [&](double half_angle) {
    codec::Sh3Rgb sh;
    const int nc = 16, nphi = 32;  // midpoints in cos(theta) are exact for bands 0-1 (linear in it)
    const double c0 = std::cos(half_angle);
    const double w = 2.0 * kPi * (1.0 - c0) / (nc * nphi);
    for (int i = 0; i < nc; ++i) {
      const double ct = 1.0 - (1.0 - c0) * (i + 0.5) / nc, st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
      for (int j = 0; j < nphi; ++j) {
        const double phi = 2.0 * kPi * (j + 0.5) / nphi;
        const glm::vec3 d = glm::normalize(static_cast<float>(ct) * axis + static_cast<float>(st * std::cos(phi)) * t1 +
                                           static_cast<float>(st * std::sin(phi)) * t2);
        codec::sh3_accumulate(sh, d, glm::vec3(1.0f, 0.8f, 0.6f), static_cast<float>(w));
      }
    }
    return sh;
  };
  for (const double degrees : {10.0, 30.0, 45.0, 60.0, 75.0}) {
    const double a = degrees * kPi / 180.0;
    EXPECT_NEAR(lobe_tan_half(cap(a)), std::tan(a), 0.01 * std::tan(a)) << degrees << " degrees";
  }
  EXPECT_EQ(lobe_tan_half(cap(kPi / 2.0)), kLobeTanFlat);  // a hemisphere: the mean cosine is 1/2
  codec::Sh3Rgb sky;
  sky.c[0] = glm::vec3(1.0f);  // uniform: no band 1
  EXPECT_EQ(lobe_tan_half(sky), kLobeTanFlat);
  EXPECT_EQ(lobe_tan_half(codec::Sh3Rgb{}), kLobeTanFlat);  // no light at all
  codec::DominantLight delta;
  delta.direction = axis;
  delta.color = glm::vec3(2.0f, 1.0f, 0.5f);
  EXPECT_LT(lobe_tan_half(codec::sh3_directional_light(delta)), 1e-3f);

  ConeParams cone;
  EXPECT_EQ(detail::dominant_cone_tan(cone, 0.5f, /*hybrid=*/true), cone.dominant_tan_half_angle);
  EXPECT_EQ(detail::dominant_cone_tan(cone, 0.5f, false), 0.5f);
  EXPECT_EQ(detail::dominant_cone_tan(cone, 0.01f, false), cone.dominant_tan_half_angle);
  EXPECT_EQ(detail::dominant_cone_tan(cone, kLobeTanFlat, false), cone.dominant_max_tan_half_angle);
}

}  // namespace
}  // namespace overcast::render
