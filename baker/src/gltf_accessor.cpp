// glTF accessors: bounds-checked reading (strides, normalized types, sparse, EXT_meshopt_compression)
// and appending. See <overcast/baker/gltf_accessor.hpp>.
#include <overcast/baker/gltf_accessor.hpp>

#include <algorithm>
#include <cstring>

#include <meshoptimizer.h>
#include <tiny_gltf.h>

#include "gltf_util.hpp"
#include "gltf_value.hpp"

namespace overcast::baker::gltf {

using detail::scene_error;
using detail::value_index;
using detail::value_number;

int component_size(int ctype) {
  switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}


double AccessorView::component(std::size_t i, int c) const {
  const unsigned char* p = data + i * stride + static_cast<std::size_t>(c * component_size(ctype));
  switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v = 0;
      std::memcpy(&v, p, 4);
      return static_cast<double>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v = 0;
      std::memcpy(&v, p, 4);
      return normalized ? v / 4294967295.0 : static_cast<double>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v = 0;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : static_cast<double>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v = 0;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : static_cast<double>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : static_cast<double>(p[0]);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<std::int8_t>(p[0]);
      return normalized ? std::max(v / 127.0, -1.0) : static_cast<double>(v);
    }
    default: return 0.0;
  }
}

std::uint32_t AccessorView::index(std::size_t i) const {
  const unsigned char* p = data + i * stride;
  switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v = 0;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v = 0;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: return p[0];
  }
}

Result<AccessorView> AccessorReader::view(int accessor_index, const std::string& what, std::initializer_list<int> types) {
  if (accessor_index < 0 || static_cast<std::size_t>(accessor_index) >= model_.accessors.size()) {
    return scene_error(path_, what + " accessor " + std::to_string(accessor_index) + " does not exist");
  }
  const std::string name = what + " accessor " + std::to_string(accessor_index);
  const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(accessor_index)];
  AccessorView v;
  v.components = type_components(a.type);
  v.ctype = a.componentType;
  v.normalized = a.normalized;
  v.count = a.count;
  const int csize = component_size(a.componentType);
  if (v.components == 0 || csize == 0 || std::find(types.begin(), types.end(), a.type) == types.end()) {
    return scene_error(path_, name + " has an unsupported type or component type");
  }
  const std::size_t elem = static_cast<std::size_t>(v.components) * static_cast<std::size_t>(csize);
  if (v.count == 0) return scene_error(path_, name + " is empty");
  if (a.bufferView >= 0) {
    auto bytes = view_bytes(a.bufferView, name);
    if (!bytes) return bytes.error();
    const tinygltf::BufferView& bv = model_.bufferViews[static_cast<std::size_t>(a.bufferView)];
    v.stride = bv.byteStride > 0 ? bv.byteStride : elem;
    if (v.stride < elem) return scene_error(path_, name + " has a byteStride smaller than its element");
    if (v.stride > (1u << 20) || v.count > (std::uint64_t{1} << 40) / v.stride) {
      return scene_error(path_, name + " has an impossible count or byteStride");
    }
    const std::uint64_t need = static_cast<std::uint64_t>(a.byteOffset) + v.stride * (v.count - 1) + elem;
    if (need > bytes->size()) {
      return scene_error(path_, name + " is out of range: needs " + std::to_string(need) + " bytes of bufferView " +
                                    std::to_string(a.bufferView) + ", which has " + std::to_string(bytes->size()));
    }
    v.data = bytes->data() + a.byteOffset;
  } else if (!a.sparse.isSparse) {
    return scene_error(path_, name + " has no bufferView and is not sparse");
  }
  if (!a.sparse.isSparse) return v;
  // Sparse: a dense copy (zeros without a bufferView) with the listed elements replaced.
  // Without a bufferView nothing in the file bounds the count: 2^22 elements at most then.
  if (!v.data && v.count > (std::size_t{1} << 22)) {
    return scene_error(path_, name + " is a sparse accessor of more than 2^22 elements without a bufferView");
  }
  auto dense = std::make_shared<std::vector<unsigned char>>(v.count * elem, 0);
  if (v.data) {
    for (std::size_t i = 0; i < v.count; ++i) std::memcpy(dense->data() + i * elem, v.data + i * v.stride, elem);
  }
  const auto& sp = a.sparse;
  if (sp.count < 1 || static_cast<std::size_t>(sp.count) > v.count) {
    return scene_error(path_, name + ": sparse count " + std::to_string(sp.count) + " is not in 1.." + std::to_string(v.count));
  }
  const auto k = static_cast<std::size_t>(sp.count);
  const int isize = sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                    : sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                    : sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                                         : 0;
  if (isize == 0) return scene_error(path_, name + ": sparse indices have a non-unsigned component type");
  auto ib = view_bytes(sp.indices.bufferView, name + " sparse indices");
  if (!ib) return ib.error();
  auto vb = view_bytes(sp.values.bufferView, name + " sparse values");
  if (!vb) return vb.error();
  if (sp.indices.byteOffset < 0 || static_cast<std::uint64_t>(sp.indices.byteOffset) + k * static_cast<std::size_t>(isize) > ib->size() ||
      sp.values.byteOffset < 0 || static_cast<std::uint64_t>(sp.values.byteOffset) + k * elem > vb->size()) {
    return scene_error(path_, name + ": sparse indices or values are out of range of their bufferViews");
  }
  for (std::size_t j = 0; j < k; ++j) {
    const unsigned char* ip = ib->data() + sp.indices.byteOffset + j * static_cast<std::size_t>(isize);
    std::uint32_t idx = 0;
    if (isize == 1) idx = ip[0];
    if (isize == 2) {
      std::uint16_t s16 = 0;
      std::memcpy(&s16, ip, 2);
      idx = s16;
    }
    if (isize == 4) std::memcpy(&idx, ip, 4);
    if (idx >= v.count) return scene_error(path_, name + ": sparse index " + std::to_string(idx) + " is out of range");
    std::memcpy(dense->data() + idx * elem, vb->data() + sp.values.byteOffset + j * elem, elem);
  }
  v.owned = dense;
  v.data = dense->data();
  v.stride = elem;
  return v;
}

Result<std::span<const unsigned char>> AccessorReader::view_bytes(int bv_index, const std::string& name) {
  if (bv_index < 0 || static_cast<std::size_t>(bv_index) >= model_.bufferViews.size()) {
    return scene_error(path_, name + " has no valid bufferView (" + std::to_string(bv_index) + ")");
  }
  const tinygltf::BufferView& bv = model_.bufferViews[static_cast<std::size_t>(bv_index)];
  const auto mo = bv.extensions.find("EXT_meshopt_compression");
  if (mo != bv.extensions.end()) {
    auto cached = meshopt_views_.find(bv_index);
    if (cached == meshopt_views_.end()) {
      auto decoded = meshopt(bv_index, bv, mo->second);
      if (!decoded) return decoded.error();
      cached = meshopt_views_.emplace(bv_index, std::move(*decoded)).first;
    }
    return std::span<const unsigned char>(cached->second);
  }
  if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= model_.buffers.size()) {
    return scene_error(path_, name + ": bufferView " + std::to_string(bv_index) + " names missing buffer " +
                                  std::to_string(bv.buffer));
  }
  const tinygltf::Buffer& buf = model_.buffers[static_cast<std::size_t>(bv.buffer)];
  if (static_cast<std::uint64_t>(bv.byteOffset) + bv.byteLength > buf.data.size()) {
    return scene_error(path_, name + ": bufferView " + std::to_string(bv_index) + " is out of range of buffer " +
                                  std::to_string(bv.buffer) + " (" + std::to_string(buf.data.size()) +
                                  " bytes; missing or short buffer?)");
  }
  return std::span<const unsigned char>(buf.data.data() + bv.byteOffset, bv.byteLength);
}

/// EXT_meshopt_compression: the decoded bytes of one bufferView (byteLength of it, zero-padded).
Result<std::vector<unsigned char>> AccessorReader::meshopt(int bv_index, const tinygltf::BufferView& bv, const tinygltf::Value& ext) {
  const std::string name = "bufferView " + std::to_string(bv_index) + " EXT_meshopt_compression";
  if (!ext.IsObject()) return scene_error(path_, name + " is not an object");
  const int buffer = value_index(ext, "buffer", -1);
  const double offset = value_number(ext, "byteOffset", 0.0);
  const double length = value_number(ext, "byteLength", -1.0), stride = value_number(ext, "byteStride", -1.0);
  const double count = value_number(ext, "count", -1.0);
  const std::string mode = ext.Has("mode") && ext.Get("mode").IsString() ? ext.Get("mode").Get<std::string>() : "";
  const std::string filter = ext.Has("filter") && ext.Get("filter").IsString() ? ext.Get("filter").Get<std::string>() : "NONE";
  if (buffer < 0 || static_cast<std::size_t>(buffer) >= model_.buffers.size()) {
    return scene_error(path_, name + " names buffer " + std::to_string(buffer) + ", which does not exist");
  }
  const tinygltf::Buffer& src = model_.buffers[static_cast<std::size_t>(buffer)];
  if (offset < 0 || length < 0 || offset + length > static_cast<double>(src.data.size())) {
    return scene_error(path_, name + ": byteOffset + byteLength is out of range of buffer " +
                                  std::to_string(buffer) + " (" + std::to_string(src.data.size()) +
                                  " bytes; missing or short buffer?)");
  }
  if (!(stride >= 1 && stride <= 256) || !(count >= 0) || count * stride > static_cast<double>(bv.byteLength) ||
      count * stride > static_cast<double>(std::size_t{1} << 31)) {
    return scene_error(path_, name + ": count x byteStride does not fit the bufferView's byteLength");
  }
  const auto n = static_cast<std::size_t>(count), size = static_cast<std::size_t>(stride);
  std::vector<unsigned char> out(bv.byteLength, 0);
  const unsigned char* in = src.data.data() + static_cast<std::size_t>(offset);
  const auto in_size = static_cast<std::size_t>(length);
  int rc = -1;
  if (mode == "ATTRIBUTES") {
    if (size % 4 != 0) return scene_error(path_, name + ": ATTRIBUTES byteStride must be a multiple of 4");
    rc = meshopt_decodeVertexBuffer(out.data(), n, size, in, in_size);
  } else if (mode == "TRIANGLES" || mode == "INDICES") {
    if (size != 2 && size != 4) return scene_error(path_, name + ": " + mode + " byteStride must be 2 or 4");
    if (mode == "TRIANGLES") {
      if (n % 3 != 0) return scene_error(path_, name + ": TRIANGLES count is not a multiple of 3");
      rc = meshopt_decodeIndexBuffer(out.data(), n, size, in, in_size);
    } else {
      rc = meshopt_decodeIndexSequence(out.data(), n, size, in, in_size);
    }
  } else {
    return scene_error(path_, name + " has unknown mode '" + mode +
                                  "' (supported: ATTRIBUTES, TRIANGLES, INDICES); re-export with gltfpack or without compression");
  }
  if (rc != 0) return scene_error(path_, name + ": the compressed data is corrupt (meshoptimizer error " + std::to_string(rc) + ")");
  if (filter == "OCTAHEDRAL") {
    if (mode != "ATTRIBUTES" || (size != 4 && size != 8)) return scene_error(path_, name + ": OCTAHEDRAL filter needs ATTRIBUTES with byteStride 4 or 8");
    meshopt_decodeFilterOct(out.data(), n, size);
  } else if (filter == "QUATERNION") {
    if (mode != "ATTRIBUTES" || size != 8) return scene_error(path_, name + ": QUATERNION filter needs ATTRIBUTES with byteStride 8");
    meshopt_decodeFilterQuat(out.data(), n, size);
  } else if (filter == "EXPONENTIAL") {
    if (mode != "ATTRIBUTES") return scene_error(path_, name + ": EXPONENTIAL filter needs ATTRIBUTES");
    meshopt_decodeFilterExp(out.data(), n, size);
  } else if (filter != "NONE") {
    return scene_error(path_, name + " has unknown filter '" + filter + "' (supported: NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL)");
  }
  return out;
}

int append_buffer_view(tinygltf::Model& model, const void* data, std::size_t bytes, int target) {
  std::vector<unsigned char>& buf = model.buffers[0].data;
  while (buf.size() % 4 != 0) buf.push_back(0);
  tinygltf::BufferView bv;
  bv.buffer = 0;
  bv.byteOffset = buf.size();
  bv.byteLength = bytes;
  bv.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  model.bufferViews.push_back(bv);
  return static_cast<int>(model.bufferViews.size() - 1);
}

int add_accessor(tinygltf::Model& model, int view, int ctype, int type, std::size_t count) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = ctype;
  a.type = type;
  a.count = count;
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size() - 1);
}

}  // namespace overcast::baker::gltf
