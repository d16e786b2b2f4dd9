// glTF 2.0 writing (tinygltf), optionally Draco-compressed: the same scene as .gltf, .glb or
// KHR_draco_mesh_compression for tests and for code-generated scenes.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include <draco/compression/encode.h>
#include <glm/common.hpp>
#include <draco/mesh/mesh.h>
#include <stb/stb_image_write.h>
#include <tiny_gltf.h>

#include "format_error.hpp"
#include "gltf_lights.hpp"
#include <overcast/baker/gltf_accessor.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/format/container.hpp>

namespace overcast::baker {


namespace {

void png_write(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<unsigned char>*>(context);
  const auto* p = static_cast<const unsigned char*>(data);
  out->insert(out->end(), p, p + size);
}

unsigned char to_srgb8(float linear) {
  const float v = std::clamp(linear, 0.0f, 1.0f);
  const float s = v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
  return static_cast<unsigned char>(std::lround(s * 255.0f));
}

Result<void> add_mesh(tinygltf::Model& model, const MeshInstance& m, const SaveOptions& options, const std::string& path) {
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  const std::size_t n = m.positions.size();
  if (n == 0 || m.indices.empty()) return {};
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const auto& p : m.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const bool has_uv = m.uvs.size() == n && n > 0;
  if (!options.draco) {
    const int pv = gltf::append_buffer_view(model, m.positions.data(), n * sizeof(glm::vec3), TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["POSITION"] = gltf::add_accessor(model, pv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    if (m.normals.size() == n) {
      const int nv = gltf::append_buffer_view(model, m.normals.data(), n * sizeof(glm::vec3), TINYGLTF_TARGET_ARRAY_BUFFER);
      prim.attributes["NORMAL"] = gltf::add_accessor(model, nv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    }
    if (has_uv) {
      const int tv = gltf::append_buffer_view(model, m.uvs.data(), n * sizeof(glm::vec2), TINYGLTF_TARGET_ARRAY_BUFFER);
      prim.attributes["TEXCOORD_0"] = gltf::add_accessor(model, tv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n);
    }
    const int iv = gltf::append_buffer_view(model, m.indices.data(), m.indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    prim.indices = gltf::add_accessor(model, iv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, m.indices.size());
  } else {
    draco::Mesh mesh;
    mesh.set_num_points(static_cast<std::uint32_t>(n));
    auto add_attribute = [&](draco::GeometryAttribute::Type type, int comps, const float* data) {
      draco::GeometryAttribute ga;
      ga.Init(type, nullptr, static_cast<std::uint8_t>(comps), draco::DT_FLOAT32, false,
              static_cast<std::int64_t>(sizeof(float)) * comps, 0);
      const int id = mesh.AddAttribute(ga, true, static_cast<std::uint32_t>(n));
      draco::PointAttribute* att = mesh.attribute(id);
      for (std::size_t i = 0; i < n; ++i) {
        att->SetAttributeValue(draco::AttributeValueIndex(static_cast<std::uint32_t>(i)), data + i * static_cast<std::size_t>(comps));
      }
      return static_cast<int>(att->unique_id());
    };
    tinygltf::Value::Object attrs;
    attrs["POSITION"] = tinygltf::Value(add_attribute(draco::GeometryAttribute::POSITION, 3, &m.positions[0].x));
    if (m.normals.size() == n) attrs["NORMAL"] = tinygltf::Value(add_attribute(draco::GeometryAttribute::NORMAL, 3, &m.normals[0].x));
    if (has_uv) attrs["TEXCOORD_0"] = tinygltf::Value(add_attribute(draco::GeometryAttribute::TEX_COORD, 2, &m.uvs[0].x));
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
      draco::Mesh::Face f;
      for (int k = 0; k < 3; ++k) f[k] = draco::PointIndex(m.indices[t + static_cast<std::size_t>(k)]);
      mesh.AddFace(f);
    }
    draco::Encoder encoder;
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, options.draco_position_bits);
    encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 12);
    encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 14);
    draco::EncoderBuffer eb;
    const draco::Status st = encoder.EncodeMeshToBuffer(mesh, &eb);
    if (!st.ok()) return Error{ErrorCode::kInternal, path + ": Draco encoding failed: " + st.error_msg_string()};
    const int dv = gltf::append_buffer_view(model, eb.data(), eb.size(), 0);
    // Accessors describe the decoded attributes; they have no bufferView of their own.
    prim.attributes["POSITION"] = gltf::add_accessor(model, -1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    if (m.normals.size() == n) prim.attributes["NORMAL"] = gltf::add_accessor(model, -1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    if (has_uv) prim.attributes["TEXCOORD_0"] = gltf::add_accessor(model, -1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n);
    prim.indices = gltf::add_accessor(model, -1, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, m.indices.size());
    tinygltf::Value::Object ext;
    ext["bufferView"] = tinygltf::Value(dv);
    ext["attributes"] = tinygltf::Value(attrs);
    prim.extensions["KHR_draco_mesh_compression"] = tinygltf::Value(ext);
  }
  auto& pos_acc = model.accessors[static_cast<std::size_t>(prim.attributes["POSITION"])];
  pos_acc.minValues = {static_cast<double>(lo.x), static_cast<double>(lo.y), static_cast<double>(lo.z)};
  pos_acc.maxValues = {static_cast<double>(hi.x), static_cast<double>(hi.y), static_cast<double>(hi.z)};

  tinygltf::Material mat;
  mat.pbrMetallicRoughness.baseColorFactor = {static_cast<double>(m.albedo_factor.x), static_cast<double>(m.albedo_factor.y),
                                              static_cast<double>(m.albedo_factor.z), 1.0};
  mat.emissiveFactor = {static_cast<double>(m.emissive_factor.x), static_cast<double>(m.emissive_factor.y),
                        static_cast<double>(m.emissive_factor.z)};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 1.0;
  mat.doubleSided = true;
  if (m.emissive_texture >= 0) mat.emissiveTexture.index = m.emissive_texture;
  if (m.albedo_texture >= 0) {
    // Textures are referenced by index into the scene's texture list, written later.
    mat.pbrMetallicRoughness.baseColorTexture.index = m.albedo_texture;
  }
  model.materials.push_back(mat);
  prim.material = static_cast<int>(model.materials.size() - 1);

  tinygltf::Mesh gm;
  gm.primitives.push_back(prim);
  model.meshes.push_back(gm);
  tinygltf::Node node;
  node.mesh = static_cast<int>(model.meshes.size() - 1);
  model.nodes.push_back(node);
  return {};
}

}  // namespace

Result<void> save_gltf(const Scene& scene, const std::string& path, const SaveOptions& options) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "overcast baker";
  model.buffers.resize(1);
  for (const MeshInstance& m : scene.meshes) {
    if (m.albedo_texture >= static_cast<int>(scene.textures.size()) || m.emissive_texture >= static_cast<int>(scene.textures.size())) {
      return Error{ErrorCode::kInvalidArgument, path + ": mesh refers to a texture that does not exist"};
    }
    auto ok = add_mesh(model, m, options, path);
    if (!ok) return ok.error();
  }
  // Dynamic meshes: nodes marked dynamic, some moved by a translation track.
  std::vector<int> dynamic_node(scene.dynamic_meshes.size(), -1);
  for (std::size_t d = 0; d < scene.dynamic_meshes.size(); ++d) {
    const MeshInstance& m = scene.dynamic_meshes[d];
    if (m.albedo_texture >= static_cast<int>(scene.textures.size()) || m.emissive_texture >= static_cast<int>(scene.textures.size())) {
      return Error{ErrorCode::kInvalidArgument, path + ": dynamic mesh refers to a texture that does not exist"};
    }
    const std::size_t before = model.nodes.size();
    auto ok = add_mesh(model, m, options, path);
    if (!ok) return ok.error();
    if (model.nodes.size() == before) continue;  // nothing to draw
    dynamic_node[d] = static_cast<int>(before);
    tinygltf::Value::Object ours{{"dynamic", tinygltf::Value(true)}};
    model.nodes.back().extras = tinygltf::Value(tinygltf::Value::Object{{"overcast", tinygltf::Value(ours)}});
  }
  if (!options.tracks.empty()) {
    tinygltf::Animation anim;
    for (const TranslationTrack& t : options.tracks) {
      if (t.dynamic_mesh >= dynamic_node.size() || dynamic_node[t.dynamic_mesh] < 0)
        return Error{ErrorCode::kInvalidArgument, path + ": a track names dynamic mesh " + std::to_string(t.dynamic_mesh) +
                                                      ", which the scene does not have (or has no triangles)"};
      bool ordered = !t.times.empty() && t.times.size() == t.translations.size();
      for (std::size_t k = 0; ordered && k < t.times.size(); ++k)
        ordered = std::isfinite(t.times[k]) && t.times[k] >= 0.0f && (k == 0 || t.times[k] > t.times[k - 1]) &&
                  std::isfinite(t.translations[k].x) && std::isfinite(t.translations[k].y) && std::isfinite(t.translations[k].z);
      if (!ordered)
        return Error{ErrorCode::kInvalidArgument, path + ": the track of dynamic mesh " + std::to_string(t.dynamic_mesh) +
                                                      " needs finite, increasing times (>= 0) and one finite translation each"};
      const int tv = gltf::append_buffer_view(model, t.times.data(), t.times.size() * sizeof(float), 0);
      const int input = gltf::add_accessor(model, tv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, t.times.size());
      model.accessors[static_cast<std::size_t>(input)].minValues = {static_cast<double>(t.times.front())};
      model.accessors[static_cast<std::size_t>(input)].maxValues = {static_cast<double>(t.times.back())};
      const int ov = gltf::append_buffer_view(model, t.translations.data(), t.translations.size() * sizeof(glm::vec3), 0);
      const int output = gltf::add_accessor(model, ov, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, t.translations.size());
      tinygltf::AnimationSampler sampler;
      sampler.input = input;
      sampler.output = output;
      sampler.interpolation = "LINEAR";
      anim.samplers.push_back(sampler);
      tinygltf::AnimationChannel channel;
      channel.sampler = static_cast<int>(anim.samplers.size() - 1);
      channel.target_node = dynamic_node[t.dynamic_mesh];
      channel.target_path = "translation";
      anim.channels.push_back(channel);
    }
    model.animations.push_back(anim);
  }
  for (const AlbedoTexture& t : scene.textures) {
    std::vector<unsigned char> pixels(static_cast<std::size_t>(t.width) * static_cast<std::size_t>(t.height) * 3);
    for (std::size_t i = 0; i < t.texels.size() && i * 3 + 2 < pixels.size(); ++i) {
      pixels[i * 3 + 0] = to_srgb8(t.texels[i].x);
      pixels[i * 3 + 1] = to_srgb8(t.texels[i].y);
      pixels[i * 3 + 2] = to_srgb8(t.texels[i].z);
    }
    std::vector<unsigned char> png;
    if (stbi_write_png_to_func(&png_write, &png, t.width, t.height, 3, pixels.data(), t.width * 3) == 0) {
      return Error{ErrorCode::kInternal, path + ": PNG encoding of a texture failed"};
    }
    tinygltf::Image img;
    img.bufferView = gltf::append_buffer_view(model, png.data(), png.size(), 0);
    img.mimeType = "image/png";
    model.images.push_back(img);
    tinygltf::Texture tex;
    tex.source = static_cast<int>(model.images.size() - 1);
    model.textures.push_back(tex);
  }
  detail::add_lights_to_model(model, scene.lights);
  // A scene of lights alone has no bytes to store: an empty data: uri would not load back.
  if (model.buffers[0].data.empty()) model.buffers.clear();
  if (options.draco) {
    model.extensionsUsed.push_back("KHR_draco_mesh_compression");
    model.extensionsRequired.push_back("KHR_draco_mesh_compression");
  }
  tinygltf::Scene s;
  for (std::size_t i = 0; i < model.nodes.size(); ++i) s.nodes.push_back(static_cast<int>(i));
  model.scenes.push_back(s);
  model.defaultScene = 0;

  std::ostringstream out;
  try {
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model, out, false, options.binary)) {
      return Error{ErrorCode::kInternal, path + ": glTF serialization failed"};
    }
  } catch (const std::exception& e) {
    return Error{ErrorCode::kInternal, path + ": glTF serialization failed: " + e.what()};
  }
  const std::string bytes = out.str();
  auto w = format::write_file_atomic(path, std::span<const std::byte>(reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()));
  if (!w) return detail::from_format(w.error());
  return {};
}

}  // namespace overcast::baker
