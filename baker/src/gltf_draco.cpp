// KHR_draco_mesh_compression primitives: positions, normals, uv sets and faces decoded in
// object space.
#include <memory>

#include <draco/compression/decode.h>
#include <tiny_gltf.h>

#include "gltf_primitive.hpp"
#include "gltf_util.hpp"
#include "gltf_value.hpp"

namespace overcast::baker::detail {

Result<void> decode_draco(const std::string& path, gltf::AccessorReader& reader, const std::string& where,
                          const tinygltf::Value& ext, DecodedPrimitive& out, int albedo_set, int emissive_set) {
  const std::string name = where + " KHR_draco_mesh_compression";
  if (!ext.IsObject() || !ext.Get("bufferView").IsNumber() || !ext.Get("attributes").IsObject()) {
    return scene_error(path, name + " lacks bufferView or attributes");
  }
  auto bytes = reader.view_bytes(value_index(ext.Get("bufferView")), name);
  if (!bytes) return bytes.error();
  draco::DecoderBuffer db;
  db.Init(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&db);
  if (!decoded.ok()) return scene_error(path, name + ": Draco decoding failed: " + decoded.status().error_msg_string());
  std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  const tinygltf::Value& attrs = ext.Get("attributes");
  auto attribute = [&](const std::string& key) -> const draco::PointAttribute* {
    if (!attrs.Has(key) || value_index(attrs.Get(key)) < 0) return nullptr;
    return mesh->GetAttributeByUniqueId(static_cast<std::uint32_t>(value_index(attrs.Get(key))));
  };
  const draco::PointAttribute* pa = attribute("POSITION");
  if (!pa || pa->num_components() < 3) return scene_error(path, name + " has no usable POSITION attribute");
  const draco::PointAttribute* na = attribute("NORMAL");
  if (na && na->num_components() < 3) na = nullptr;
  const draco::PointAttribute* ta = attribute("TEXCOORD_" + std::to_string(albedo_set));
  if (ta && ta->num_components() < 2) ta = nullptr;
  const draco::PointAttribute* ea = attribute("TEXCOORD_" + std::to_string(emissive_set));
  if (ea && ea->num_components() < 2) ea = nullptr;
  const std::size_t n = mesh->num_points();
  out.pos.resize(n);
  if (na) out.nrm.resize(n);
  if (ta) out.uvs.resize(n);
  if (ea) out.emissive_uvs.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const draco::PointIndex pi(static_cast<std::uint32_t>(i));
    float v[3] = {0, 0, 0};
    pa->ConvertValue<float, 3>(pa->mapped_index(pi), v);
    out.pos[i] = glm::dvec3(v[0], v[1], v[2]);
    if (na) {
      na->ConvertValue<float, 3>(na->mapped_index(pi), v);
      out.nrm[i] = glm::dvec3(v[0], v[1], v[2]);
    }
    float t[2] = {0, 0};
    if (ta) {
      ta->ConvertValue<float, 2>(ta->mapped_index(pi), t);
      out.uvs[i] = glm::vec2(t[0], t[1]);
    }
    if (ea) {
      ea->ConvertValue<float, 2>(ea->mapped_index(pi), t);
      out.emissive_uvs[i] = glm::vec2(t[0], t[1]);
    }
  }
  out.tris.resize(static_cast<std::size_t>(mesh->num_faces()) * 3);
  for (std::uint32_t f = 0; f < mesh->num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) out.tris[f * 3 + static_cast<std::uint32_t>(k)] = face[k].value();
  }
  return {};
}

}  // namespace overcast::baker::detail
