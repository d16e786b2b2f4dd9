// Materials and textures of a glTF model as the baker uses them: base colour / diffuse albedo,
// alpha modes, emission, KHR_texture_transform; textures decoded into linear light.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include <tiny_gltf.h>

#include "gltf_primitive.hpp"
#include "gltf_util.hpp"
#include "gltf_value.hpp"

namespace overcast::baker::detail {
namespace {

/// KHR_texture_transform (`ext`: the extension's object) into `ref`. The rotation follows the
/// implementations and the sample model (KhronosGroup/glTF#1563): rotation r turns uv (1, 0)
/// into (cos r, -sin r), i.e. counter-clockwise in the v-down uv space.
void texture_transform(const tinygltf::Value& ext, TextureRef& ref) {
  if (!ext.IsObject()) return;
  const double ox = value_array(ext, "offset", 0, 0.0), oy = value_array(ext, "offset", 1, 0.0);
  const double sx = value_array(ext, "scale", 0, 1.0), sy = value_array(ext, "scale", 1, 1.0);
  const double r = value_number(ext, "rotation", 0.0);
  const double c = std::cos(r), s = std::sin(r);
  ref.m = {c * sx, s * sy, ox, -s * sx, c * sy, oy};
  if (ext.Has("texCoord") && ext.Get("texCoord").IsNumber()) ref.texcoord = value_index(ext.Get("texCoord"));
}

TextureRef texture_ref(const tinygltf::TextureInfo& info) {
  TextureRef ref;
  ref.texture = info.index;
  ref.texcoord = info.texCoord;
  const auto it = info.extensions.find("KHR_texture_transform");
  if (it != info.extensions.end()) texture_transform(it->second, ref);
  return ref;
}

/// A textureInfo given as a JSON value (inside another extension).
TextureRef texture_ref(const tinygltf::Value& info) {
  TextureRef ref;
  if (!info.IsObject()) return ref;
  ref.texture = value_index(info, "index", -1);
  ref.texcoord = value_index(info, "texCoord", 0);
  if (info.Has("extensions") && info.Get("extensions").IsObject() && info.Get("extensions").Has("KHR_texture_transform")) {
    texture_transform(info.Get("extensions").Get("KHR_texture_transform"), ref);
  }
  return ref;
}

}  // namespace

Result<void> Materials::material(const std::string& where, int material_index, DecodedPrimitive& out) {
  if (material_index < 0) return {};
  if (static_cast<std::size_t>(material_index) >= model_.materials.size()) {
    return scene_error(path_, where + " uses material " + std::to_string(material_index) + ", which does not exist");
  }
  const tinygltf::Material& mat = model_.materials[static_cast<std::size_t>(material_index)];
  MaterialInfo& info = out.material;
  const auto& pbr = mat.pbrMetallicRoughness;
  std::array<double, 4> base{1, 1, 1, 1};
  for (std::size_t k = 0; k < 4 && k < pbr.baseColorFactor.size(); ++k) base[k] = pbr.baseColorFactor[k];
  info.albedo_texture = texture_ref(pbr.baseColorTexture);
  // KHR_materials_pbrSpecularGlossiness: the diffuse colour is the albedo.
  const auto sg = mat.extensions.find("KHR_materials_pbrSpecularGlossiness");
  if (sg != mat.extensions.end() && sg->second.IsObject()) {
    for (int k = 0; k < 4; ++k) base[static_cast<std::size_t>(k)] = value_array(sg->second, "diffuseFactor", k, 1.0);
    info.albedo_texture = sg->second.Has("diffuseTexture") ? texture_ref(sg->second.Get("diffuseTexture")) : TextureRef{};
  }
  // KHR_materials_unlit: the base colour is the albedo too (nothing else to do).
  for (int k = 0; k < 3; ++k) {
    const double c = std::isfinite(base[static_cast<std::size_t>(k)]) ? base[static_cast<std::size_t>(k)] : 1.0;
    info.albedo[k] = static_cast<float>(std::clamp(c, 0.0, 1.0));
  }
  info.alpha = static_cast<float>(std::isfinite(base[3]) ? std::clamp(base[3], 0.0, 1.0) : 1.0);
  if (mat.alphaMode == "MASK") {
    info.alpha_mode = AlphaMode::kMask;
    info.alpha_cutoff = static_cast<float>(std::isfinite(mat.alphaCutoff) ? std::clamp(mat.alphaCutoff, 0.0, 2.0) : 0.5);
  } else if (mat.alphaMode == "BLEND") {
    info.alpha_mode = AlphaMode::kBlend;
  }
  // Emission: emissiveFactor x KHR_materials_emissive_strength.
  double strength = 1.0;
  const auto es = mat.extensions.find("KHR_materials_emissive_strength");
  if (es != mat.extensions.end()) strength = std::max(0.0, value_number(es->second, "emissiveStrength", 1.0));
  for (int k = 0; k < 3 && static_cast<std::size_t>(k) < mat.emissiveFactor.size(); ++k) {
    const double e = mat.emissiveFactor[static_cast<std::size_t>(k)];
    info.emissive[k] = static_cast<float>(std::isfinite(e) ? std::clamp(e, 0.0, 1.0) * std::min(strength, 1e30) : 0.0);
  }
  info.emissive_texture = texture_ref(mat.emissiveTexture);
  if (info.albedo_texture.texture >= 0) {
    auto t = texture(where, info.albedo_texture.texture, "base colour texture");
    if (!t) return t.error();
    out.albedo_texture = *t;
  }
  if (info.emissive_texture.texture >= 0) {
    auto t = texture(where, info.emissive_texture.texture, "emissiveTexture");
    if (!t) return t.error();
    out.emissive_texture = *t;
  }
  return {};
}

/// glTF texture `tex` decoded into Scene::textures (sRGB removed, alpha kept); its index there.
Result<int> Materials::texture(const std::string& where, int tex, const std::string& role) {
  if (tex < 0 || static_cast<std::size_t>(tex) >= model_.textures.size()) {
    return scene_error(path_, where + ": " + role + " " + std::to_string(tex) + " does not exist");
  }
  const int source = model_.textures[static_cast<std::size_t>(tex)].source;
  if (source < 0 || static_cast<std::size_t>(source) >= model_.images.size()) {
    return scene_error(path_, "texture " + std::to_string(tex) + " has no valid image source (texture extensions such as "
                              "KHR_texture_basisu or EXT_texture_webp are not supported: add a PNG or JPEG source)");
  }
  auto cached = image_to_texture_.find(source);
  if (cached != image_to_texture_.end()) return cached->second;
  const tinygltf::Image& img = model_.images[static_cast<std::size_t>(source)];
  const std::string image_name = "image " + std::to_string(source);
  if (img.image.empty() && !img.uri.empty() && img.uri.rfind("data:", 0) != 0) {
    std::string tried = detail::percent_decode(img.uri);
    if (folder_) tried = (*folder_ / tried).lexically_normal().string();
    return scene_error(path_, image_name + " ('" + img.uri + "') could not be read: file not found or unreadable (tried " +
                                  tried + ")");
  }
  const int comps = img.component;
  const int bytes_per = img.bits == 16 ? 2 : 1;
  if (img.width <= 0 || img.height <= 0 || comps < 1 || comps > 4 ||
      img.image.size() < static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) *
                             static_cast<std::size_t>(comps * bytes_per)) {
    return scene_error(path_, image_name + (img.uri.empty() || img.uri.rfind("data:", 0) == 0 ? "" : " ('" + img.uri + "')") +
                                  " could not be decoded (PNG and JPEG are supported)");
  }
  AlbedoTexture t;
  t.width = img.width;
  t.height = img.height;
  t.texels.resize(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
  auto raw = [&](std::size_t texel, int c) {
    const std::size_t at = (texel * static_cast<std::size_t>(comps) + static_cast<std::size_t>(c)) * static_cast<std::size_t>(bytes_per);
    if (bytes_per == 2) {
      std::uint16_t s = 0;
      std::memcpy(&s, img.image.data() + at, 2);
      return static_cast<float>(s) / 65535.0f;
    }
    return static_cast<float>(img.image[at]) / 255.0f;
  };
  // Colour textures are sRGB-encoded; the tracer works in linear light. Alpha is linear.
  auto channel = [&](std::size_t texel, int c) {
    const float v = raw(texel, c);
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
  };
  const bool has_alpha = comps == 2 || comps == 4;
  if (has_alpha) t.alpha.resize(t.texels.size());
  bool opaque = true;
  for (std::size_t i = 0; i < t.texels.size(); ++i) {
    if (comps >= 3) {
      t.texels[i] = glm::vec3(channel(i, 0), channel(i, 1), channel(i, 2));
    } else {
      t.texels[i] = glm::vec3(channel(i, 0));
    }
    if (has_alpha) {
      t.alpha[i] = raw(i, comps - 1);
      opaque = opaque && t.alpha[i] >= 1.0f;
    }
  }
  if (opaque) t.alpha.clear();
  const int id = static_cast<int>(textures_.size());
  textures_.push_back(std::move(t));
  image_to_texture_[source] = id;
  return id;
}

void transform_uvs(std::vector<glm::vec2>& uvs, const TextureRef& ref) {
  const auto& m = ref.m;
  for (glm::vec2& uv : uvs) {
    const double u = static_cast<double>(uv.x), v = static_cast<double>(uv.y);
    const double tu = m[0] * u + m[1] * v + m[2], tv = m[3] * u + m[4] * v + m[5];
    // Beyond 2^24 a float uv has no fraction left: any texel is as good (REPEAT wraps).
    uv = std::fabs(tu) < 1e30 && std::fabs(tv) < 1e30 ? glm::vec2(static_cast<float>(tu), static_cast<float>(tv)) : glm::vec2(0.0f);
  }
}

}  // namespace overcast::baker::detail
