// The CPU reference backend: a rasterizer following Vulkan's rules (pixel centres, top-left
// fill, near-plane clipping, perspective-correct attributes, LESS depth test in draw order) and
// the shading model of shading_model.hpp. Slow on purpose: it is the oracle for the GPU path.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include "frame.hpp"
#include <overcast/render/constants_shading.hpp>
#include <overcast/render/renderer.hpp>
#include <overcast/render/shading_model.hpp>

namespace overcast::render {

namespace {

// A clip-space vertex with the attributes the G-buffer pass interpolates.
struct ClipVertex {
  glm::vec4 clip;
  glm::vec3 position;
  glm::vec3 normal;
  glm::vec2 lum;
};

ClipVertex lerp(const ClipVertex& a, const ClipVertex& b, float t) {
  return {a.clip + (b.clip - a.clip) * t, a.position + (b.position - a.position) * t,
          a.normal + (b.normal - a.normal) * t, a.lum + (b.lum - a.lum) * t};
}

struct GBuffer {
  std::uint32_t width = 0, height = 0;
  std::vector<glm::vec4> position_depth;  // xyz world, w view depth (0: empty)
  std::vector<glm::vec4> normal_mesh;     // xyz normal, w mesh index + 1 (0: empty)
  std::vector<glm::vec4> luminance;       // base, directional, has, 0
  std::vector<float> depth;
};

// Top-left rule for a counter-clockwise (positive area, y down) triangle: an edge owns the pixel
// centres on it when it is a top edge (horizontal, pointing left) or a left edge (pointing up).
bool top_left(const glm::dvec2& a, const glm::dvec2& b) {
  const glm::dvec2 e = b - a;
  return (e.y == 0.0 && e.x < 0.0) || e.y < 0.0;
}

// Screen positions, edge functions and barycentrics are in double: a triangle clipped at the
// near plane has a vertex at w = z_near (millimetres) whose screen position is 1e5 pixels away,
// and float edge functions there lose the 1e-5 of depth that separates a floor from a ground 5 cm
// under it (stripes of the ground shown through the floor).
void raster_triangle(GBuffer& g, const detail::Frame& frame, const std::array<ClipVertex, 3>& v,
                     float mesh_tag, bool has_lum) {
  const double w = static_cast<double>(g.width), h = static_cast<double>(g.height);
  std::array<glm::dvec2, 3> s{};
  std::array<double, 3> z{}, inv_w{};
  for (int i = 0; i < 3; ++i) {
    inv_w[i] = 1.0 / static_cast<double>(v[i].clip.w);
    s[i] = {(static_cast<double>(v[i].clip.x) * inv_w[i] * 0.5 + 0.5) * w,
            (static_cast<double>(v[i].clip.y) * inv_w[i] * 0.5 + 0.5) * h};
    z[i] = static_cast<double>(v[i].clip.z) * inv_w[i];
  }
  const auto edge = [](const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& p) {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
  };
  double area = edge(s[0], s[1], s[2]);
  if (area == 0.0 || !std::isfinite(area)) return;
  std::array<int, 3> o = {0, 1, 2};
  if (area < 0.0) {  // both faces are drawn: orient every triangle the same way
    std::swap(o[1], o[2]);
    area = -area;
  }
  const glm::dvec2 a = s[o[0]], b = s[o[1]], c = s[o[2]];
  const bool tl0 = top_left(b, c), tl1 = top_left(c, a), tl2 = top_left(a, b);
  const double fw = w - 1.0, fh = h - 1.0;
  const int x0 = static_cast<int>(std::clamp(std::floor(std::min({a.x, b.x, c.x})), 0.0, fw));
  const int x1 = static_cast<int>(std::clamp(std::ceil(std::max({a.x, b.x, c.x})), -1.0, fw));
  const int y0 = static_cast<int>(std::clamp(std::floor(std::min({a.y, b.y, c.y})), 0.0, fh));
  const int y1 = static_cast<int>(std::clamp(std::ceil(std::max({a.y, b.y, c.y})), -1.0, fh));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const glm::dvec2 p(static_cast<double>(x) + 0.5, static_cast<double>(y) + 0.5);
      const double e0 = edge(b, c, p), e1 = edge(c, a, p), e2 = edge(a, b, p);
      if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) continue;
      if ((e0 == 0.0 && !tl0) || (e1 == 0.0 && !tl1) || (e2 == 0.0 && !tl2)) continue;
      const std::array<double, 3> bary = {e0 / area, e1 / area, e2 / area};
      double depth_d = 0.0, pw_d = 0.0;
      std::array<double, 3> pb_d{};
      for (int i = 0; i < 3; ++i) {
        depth_d += bary[i] * z[o[i]];
        pb_d[i] = bary[i] * inv_w[o[i]];
        pw_d += pb_d[i];
      }
      const float depth = static_cast<float>(depth_d);
      std::array<float, 3> pb{};
      for (int i = 0; i < 3; ++i) pb[i] = static_cast<float>(pb_d[i] / pw_d);  // perspective-correct weights
      if (depth < 0.0f || depth > 1.0f) continue;
      const std::size_t idx = static_cast<std::size_t>(y) * g.width + static_cast<std::size_t>(x);
      if (!(depth < g.depth[idx])) continue;
      glm::vec3 pos(0.0f), nrm(0.0f);
      glm::vec2 lum(0.0f);
      for (int i = 0; i < 3; ++i) {
        const float k = pb[i];
        pos += v[o[i]].position * k;
        nrm += v[o[i]].normal * k;
        lum += v[o[i]].lum * k;
      }
      nrm = glm::normalize(nrm);
      const bool front = glm::dot(nrm, frame.eye - pos) >= 0.0f;
      if (!front) nrm = -nrm;  // two-sided: face the viewer
      g.depth[idx] = depth;
      g.position_depth[idx] = glm::vec4(pos, glm::dot(pos - frame.eye, frame.forward));
      g.normal_mesh[idx] = glm::vec4(nrm, mesh_tag);
      g.luminance[idx] = glm::vec4(lum, has_lum ? 1.0f : 0.0f, front ? 1.0f : 0.0f);  // w: the front face
    }
  }
}

// Sutherland-Hodgman against the Vulkan near plane z >= 0 (clip space), then a fan.
void draw_triangle(GBuffer& g, const detail::Frame& frame, const std::array<ClipVertex, 3>& tri,
                   float mesh_tag, bool has_lum) {
  std::array<ClipVertex, 4> poly{};
  int count = 0;
  for (int i = 0; i < 3; ++i) {
    const ClipVertex& cur = tri[i];
    const ClipVertex& nxt = tri[(i + 1) % 3];
    const bool in_cur = cur.clip.z >= 0.0f, in_nxt = nxt.clip.z >= 0.0f;
    if (in_cur) poly[count++] = cur;
    if (in_cur != in_nxt) poly[count++] = lerp(cur, nxt, cur.clip.z / (cur.clip.z - nxt.clip.z));
  }
  for (int i = 1; i + 1 < count; ++i) raster_triangle(g, frame, {poly[0], poly[i], poly[i + 1]}, mesh_tag, has_lum);
}

class CpuRenderer final : public Renderer {
 public:
  Result<void> set_scene(const Scene& scene) override {
    if (auto ok = validate_scene(scene); !ok) return ok;
    scene_ = scene;
    field_ = ProbeField(scene_.lighting.records);
    atlas_.reset(scene_.lighting, field_);
    // The records are decoded here, once, with the codec (the oracle for the shader decode); the
    // scene keeps no pointer into the caller's (mapped) records afterwards.
    bool any_records = false;
    for (Mesh& mesh : scene_.meshes) {
      if (mesh.luminance_first == Mesh::kNoRecords) continue;
      any_records = true;
      mesh.vertex_luminance.resize(mesh.positions.size());
      for (std::size_t v = 0; v < mesh.positions.size(); ++v)
        mesh.vertex_luminance[v] = codec::decode_vertex_luminance(scene.luminance_records[mesh.luminance_first + v]);
      mesh.luminance_first = Mesh::kNoRecords;
    }
    shape_ = SceneShape::of(scene);
    scene_.luminance_records = {};
    scene_.luminance_mapping = {};
    stats_.luminance_path = any_records ? "cpu" : "none";
    stats_.uploaded_bytes = 0;
    stats_.probe_updates = 0;
    return {};
  }

  Result<void> update_scene(const Scene& scene, const SceneChanges& changes) override {
    OVERCAST_TRY(validate_scene_update(shape_, scene, changes));
    stats_.probe_updates = 0;
    for (std::uint32_t m : changes.moved_meshes) {
      scene_.meshes[m].positions = scene.meshes[m].positions;
      scene_.meshes[m].normals = scene.meshes[m].normals;
    }
    // Meshes rebound, and meshes whose records were rewritten in place, are decoded again.
    std::vector<std::uint32_t> decode(changes.luminance_meshes.begin(), changes.luminance_meshes.end());
    if (!changes.luminance_ranges.empty()) {
      for (std::uint32_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& given = scene.meshes[m];
        if (given.luminance_first == Mesh::kNoRecords) continue;
        for (const RecordRange& r : changes.luminance_ranges)
          if (r.first < given.luminance_first + given.positions.size() && given.luminance_first < r.first + r.count) {
            decode.push_back(m);
            break;
          }
      }
      std::sort(decode.begin(), decode.end());  // a mesh rebound into a rewritten range is decoded once
      decode.erase(std::unique(decode.begin(), decode.end()), decode.end());
    }
    for (std::uint32_t m : decode) {
      Mesh& mesh = scene_.meshes[m];
      const Mesh& given = scene.meshes[m];
      mesh.vertex_luminance = given.vertex_luminance;
      if (given.luminance_first != Mesh::kNoRecords) {
        mesh.vertex_luminance.resize(given.positions.size());
        for (std::size_t v = 0; v < given.positions.size(); ++v)
          mesh.vertex_luminance[v] = codec::decode_vertex_luminance(scene.luminance_records[given.luminance_first + v]);
        stats_.luminance_path = "cpu";
      }
    }
    for (std::uint32_t b : changes.boxes) scene_.lighting.boxes[b] = scene.lighting.boxes[b];
    for (std::uint32_t b : changes.blocks) scene_.lighting.blocks[b] = scene.lighting.blocks[b];
    if (!changes.probe_ranges.empty()) {
      // The records are read in place (the same spans): the kd-tree and every block follow them.
      for (const ProbeRange& r : changes.probe_ranges) stats_.probe_updates += r.count;
      field_ = ProbeField(scene_.lighting.records);
    }
    // New probes change every evaluated block; the caller's given blocks stay as they are.
    if (!changes.probe_ranges.empty() && !atlas_.given()) {
      atlas_.reset(scene_.lighting, field_);
    } else {
      for (std::uint32_t b : changes.boxes) OVERCAST_TRY(atlas_.set_box(b, scene_.lighting.boxes[b]));
      for (std::uint32_t b : changes.blocks) OVERCAST_TRY(atlas_.set_block(b, scene_.lighting.blocks[b]));
    }
    stats_.uploaded_bytes = 0;
    return {};
  }

  Result<Image> render(const RenderRequest& req) override {
    OVERCAST_TRY(validate_request(req));
    const auto start = std::chrono::steady_clock::now();
    const detail::Frame frame = detail::make_frame(req.camera, req.width, req.height);
    GBuffer g;
    g.width = req.width;
    g.height = req.height;
    const std::size_t n = static_cast<std::size_t>(req.width) * req.height;
    g.position_depth.assign(n, glm::vec4(0.0f));
    g.normal_mesh.assign(n, glm::vec4(0.0f));
    g.luminance.assign(n, glm::vec4(0.0f));
    g.depth.assign(n, 1.0f);
    for (std::size_t m = 0; m < scene_.meshes.size(); ++m) {
      const Mesh& mesh = scene_.meshes[m];
      const bool has_lum = !mesh.vertex_luminance.empty();
      for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        std::array<ClipVertex, 3> tri{};
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t i = mesh.indices[t + static_cast<std::size_t>(k)];
          const glm::vec3 p = mesh.positions[i];
          tri[k].clip = frame.view_proj * glm::vec4(p, 1.0f);
          tri[k].position = p;
          tri[k].normal = mesh.normals[i];
          tri[k].lum = has_lum ? glm::vec2(mesh.vertex_luminance[i].base, mesh.vertex_luminance[i].directional)
                               : glm::vec2(0.0f);
        }
        draw_triangle(g, frame, tri, static_cast<float>(m + 1), has_lum);
      }
    }

    stats_.atlas_evaluations = atlas_.update(req.features.occlusion, req.features.object_shadow);
    std::vector<AtlasBlock> blocks;
    blocks.reserve(atlas_.size());
    for (std::size_t b = 0; b < atlas_.size(); ++b) blocks.push_back(atlas_.block(b));

    Image img;
    img.width = req.width;
    img.height = req.height;
    img.rgba.assign(n * 4, 0.0f);
    const detail::DepthView dv{g.position_depth.data(), g.width, g.height};
    const DirectLight& direct = scene_.lighting.direct;
    const Features& f = req.features;
    for (std::size_t i = 0; i < n; ++i) {
      float* out = &img.rgba[i * 4];
      const glm::vec4 nm = g.normal_mesh[i];
      if (nm.w <= 0.0f) {
        out[0] = req.background.x;
        out[1] = req.background.y;
        out[2] = req.background.z;
        continue;
      }
      const Mesh& mesh = scene_.meshes[static_cast<std::size_t>(nm.w) - 1];
      const glm::vec3 p(g.position_depth[i]);
      const glm::vec3 nrm(nm);
      const codec::Sh3Rgb radiance =
          mesh.per_pixel_probes
              ? field_.radiance(p, nrm, f.occlusion)
              : sample_atlas_block(blocks[mesh.atlas_box], box_local(atlas_.box(mesh.atlas_box), p));
      const IrradianceTerms terms = irradiance_terms(radiance, nrm, f);
      const glm::vec4 lum = g.luminance[i];
      const bool hybrid = f.hybrid && lum.z > 0.5f;
      float vis_dom = 1.0f;
      if (f.cone_dominant && f.dominant && terms.n_dot_l > 0.0f)
        vis_dom = detail::cone_visibility(frame, dv, req.cone, p, nrm, terms.dominant_dir, req.cone.max_distance,
                                          detail::dominant_cone_tan(req.cone, terms.lobe_tan_half, hybrid), true);
      glm::vec3 e = terms.ambient + terms.dominant_color * (terms.n_dot_l * vis_dom);
      if (hybrid) {
        e = combine_hybrid_lit({lum.x, lum.y}, codec::hybrid_cosine(mesh.luminance_version, terms.n_dot_l), vis_dom, e);
      }
      if (direct.kind != DirectLight::Kind::kNone) {
        glm::vec3 l = direct.direction;
        glm::vec3 ei = direct.irradiance;
        float max_d = req.cone.max_distance;
        if (direct.kind == DirectLight::Kind::kPoint) {
          const glm::vec3 v = direct.position - p;
          const float d2 = std::max(glm::dot(v, v), 1e-8f);
          const float d = std::sqrt(d2);
          l = v / d;
          ei /= d2;
          max_d = std::min(max_d, d);
        }
        const float ndl = glm::dot(nrm, l);
        if (ndl > 0.0f) {
          float vis = 1.0f;
          if (f.cone_direct && max_d > kConeStartDistance)
            vis = detail::cone_visibility(frame, dv, req.cone, p, nrm, l, max_d, req.cone.direct_tan_half_angle, false);
          e += ei * (ndl * vis);
        }
      }
      const glm::vec3 c = mesh.albedo * e * (1.0f / codec::kPi) + (lum.w > 0.5f ? mesh.emission : glm::vec3(0.0f));
      out[0] = c.x;
      out[1] = c.y;
      out[2] = c.z;
      out[3] = 1.0f;
    }
    stats_.frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return img;
  }

  Result<void> set_atlas_box(std::size_t index, const AtlasBox& box) override { return atlas_.set_box(index, box); }

  RenderStats stats() const override { return stats_; }

 private:
  Scene scene_;
  SceneShape shape_;
  ProbeField field_;  // points into scene_.lighting.records
  ObjectAtlas atlas_;  // points to field_; one block per scene_.lighting.boxes entry
  RenderStats stats_ = [] {
    RenderStats s;
    s.backend = "cpu";
    s.device_name = "cpu";
    return s;
  }();
};

}  // namespace

std::unique_ptr<Renderer> make_cpu_renderer() { return std::make_unique<CpuRenderer>(); }

}  // namespace overcast::render
