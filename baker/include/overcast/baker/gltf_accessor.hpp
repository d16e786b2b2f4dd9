// glTF accessors of a tinygltf model, read and written in one place: the scene loader, the glTF
// writer and the tool's glTF commands (convert --gltf-lighting, export) all use these.
// Reading is bounds-checked (tinygltf trusts the file): byte strides, normalized integer types,
// sparse accessors and EXT_meshopt_compression bufferViews; every error names the file and the
// accessor ("PATH: WHAT accessor N ...", ErrorCode::kBadInput).
// Not thread-safe: an AccessorReader caches decoded bufferViews; use one per thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <overcast/baker/result.hpp>

namespace tinygltf {
class Model;
struct BufferView;
class Value;
}  // namespace tinygltf

namespace overcast::baker::gltf {

/// Bytes of a glTF component type (TINYGLTF_COMPONENT_TYPE_*), 0 for an unknown one.
int component_size(int ctype);
/// Components of a glTF accessor type (SCALAR..VEC4), 0 for another one (matrices).
int type_components(int type);

/// A bounds-checked strided view of an accessor's elements.
struct AccessorView {
  const unsigned char* data = nullptr;
  std::size_t stride = 0;
  std::size_t count = 0;
  int components = 0;
  int ctype = 0;
  bool normalized = false;
  std::shared_ptr<const std::vector<unsigned char>> owned;  ///< a sparse accessor's dense copy

  /// Component c of element i as a number (normalized integers mapped to [0, 1] or [-1, 1]).
  double component(std::size_t i, int c) const;
  /// Element i of an index accessor (unsigned byte, short or int).
  std::uint32_t index(std::size_t i) const;
};

/// Reads the accessors of one model (kept by reference: it must outlive the reader); errors
/// start with `path`.
class AccessorReader {
 public:
  AccessorReader(std::string path, const tinygltf::Model& model) : path_(std::move(path)), model_(model) {}

  /// Accessor `accessor_index`, named "WHAT accessor N" in errors, whose type must be one of
  /// `types` (TINYGLTF_TYPE_*): non-empty, inside its bufferView, sparse elements applied.
  Result<AccessorView> view(int accessor_index, const std::string& what, std::initializer_list<int> types);

  /// The bytes of a bufferView (bounds-checked), EXT_meshopt_compression decoded on first use.
  Result<std::span<const unsigned char>> view_bytes(int bv_index, const std::string& name);

 private:
  Result<std::vector<unsigned char>> meshopt(int bv_index, const tinygltf::BufferView& bv, const tinygltf::Value& ext);

  std::string path_;
  const tinygltf::Model& model_;
  std::map<int, std::vector<unsigned char>> meshopt_views_;
};

/// Appends `bytes` bytes to buffer 0 (4-byte aligned; the buffer must exist) as a new bufferView
/// with `target` (0: none); returns its index.
int append_buffer_view(tinygltf::Model& model, const void* data, std::size_t bytes, int target);

/// Appends a tightly packed accessor over bufferView `view` (-1: none, e.g. a Draco primitive's
/// attributes); returns its index.
int add_accessor(tinygltf::Model& model, int view, int ctype, int type, std::size_t count);

}  // namespace overcast::baker::gltf
