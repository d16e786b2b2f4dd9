// glTF 2.0 loading: the file, its JSON checks (extensionsRequired, uris) and tinygltf with a
// file system confined to the scene's folder. gltf_convert.cpp turns the model into a Scene.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <string>

#include <draco/compression/decode.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>
#include <xxhash.h>

#include "format_error.hpp"
#include "gltf_util.hpp"
#include <overcast/baker/scene.hpp>
#include <overcast/format/json_depth.hpp>

namespace overcast::baker {

using detail::scene_error;

namespace detail {

Result<std::vector<std::uint8_t>> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::kIo, path + ": cannot open file"};
  std::vector<std::uint8_t> bytes;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return Error{ErrorCode::kIo, path + ": cannot read file"};
  in.seekg(0, std::ios::beg);
  bytes.resize(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    return Error{ErrorCode::kIo, path + ": cannot read file"};
  }
  return bytes;
}

std::string percent_decode(const std::string& uri) {
  std::string out;
  out.reserve(uri.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) >= 0 &&
        hex(uri[i + 2]) >= 0) {
      out.push_back(static_cast<char>(hex(uri[i + 1]) * 16 + hex(uri[i + 2])));
      i += 2;
    } else {
      out.push_back(uri[i]);
    }
  }
  return out;
}

std::string uri_problem(const std::string& raw) {
  if (raw.rfind("data:", 0) == 0) return "";
  const std::string uri = percent_decode(raw);
  if (uri.empty()) return "is empty";
  if (uri.find('\0') != std::string::npos) return "contains a NUL byte";
  if (uri[0] == '/' || uri[0] == '\\') return "is an absolute path";
  // A scheme ("http:", "file:") or a drive letter ("C:") before the first separator.
  const std::size_t colon = uri.find(':');
  const std::size_t sep = uri.find_first_of("/\\");
  if (colon != std::string::npos && (sep == std::string::npos || colon < sep)) {
    return "is absolute or remote (only relative paths and data: uris are allowed)";
  }
  int depth = 0;
  std::size_t start = 0;
  while (start <= uri.size()) {
    std::size_t end = uri.find_first_of("/\\", start);
    if (end == std::string::npos) end = uri.size();
    const std::string part = uri.substr(start, end - start);
    if (part == "..") {
      if (--depth < 0) return "leaves the scene's folder";
    } else if (!part.empty() && part != ".") {
      ++depth;
    }
    start = end + 1;
  }
  return "";
}

}  // namespace detail

namespace {

/// Extensions a file may require: each is honoured (baker/README.md says how).
const std::set<std::string>& supported_required_extensions() {
  static const std::set<std::string> names = {
      "KHR_draco_mesh_compression",  "KHR_mesh_quantization",  "EXT_meshopt_compression",
      "EXT_mesh_gpu_instancing",     "KHR_texture_transform",  "KHR_materials_unlit",
      "KHR_materials_pbrSpecularGlossiness", "KHR_materials_emissive_strength", "KHR_lights_punctual"};
  return names;
}

std::string supported_list() {
  std::string out;
  for (const std::string& n : supported_required_extensions()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// What to do about a required extension this loader does not support.
std::string advice(const std::string& name) {
  if (name == "KHR_texture_basisu" || name == "EXT_texture_webp" || name == "EXT_texture_avif" ||
      name == "MSFT_texture_dds") {
    return "re-export the textures as PNG or JPEG";
  }
  if (name == "EXT_meshopt_compression" || name == "KHR_meshopt_compression") {
    return "re-export without mesh compression (or with EXT_meshopt_compression / KHR_draco_mesh_compression)";
  }
  return "re-export without it, or list it only in extensionsUsed if the file works without it";
}

/// The JSON chunk of a .glb, or the whole file for .gltf.
Result<std::string> json_text(const std::string& path, std::span<const std::uint8_t> bytes, bool& binary) {
  binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (!binary) return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  if (bytes.size() < 20) return scene_error(path, "truncated .glb header");
  const std::uint32_t length = u32(12);
  const std::uint32_t type = u32(16);
  if (type != 0x4E4F534Au || static_cast<std::uint64_t>(length) + 20 > bytes.size()) {
    return scene_error(path, ".glb first chunk is not a JSON chunk within the file");
  }
  return std::string(reinterpret_cast<const char*>(bytes.data() + 20), length);
}

/// Checks done on the raw JSON before tinygltf touches the file system. Returns the JSON to
/// load: the same text, or a rewrite when Draco primitives carry an `indices` accessor without a
/// bufferView (valid glTF, but tinygltf 2.7 rejects it; Draco supplies the faces anyway).
Result<std::string> precheck_json(const std::string& path, const std::string& text) {
  // tinygltf converts JSON values (extras, extensions) recursively: bound the depth first.
  if (const std::string deep = format::json_nesting_problem(text); !deep.empty()) return scene_error(path, deep);
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return scene_error(path, "not a valid glTF JSON document");
  if (doc.contains("extensionsRequired")) {
    const auto& req = doc["extensionsRequired"];
    if (!req.is_array()) return scene_error(path, "extensionsRequired is not an array");
    for (const auto& e : req) {
      if (!e.is_string()) return scene_error(path, "extensionsRequired holds a non-string");
      const std::string name = e.get<std::string>();
      if (supported_required_extensions().count(name) == 0) {
        return scene_error(path, "requires unsupported extension '" + name + "': " + advice(name) +
                                     " (supported: " + supported_list() + ")");
      }
    }
  }
  bool rewritten = false;
  for (const char* key : {"buffers", "images"}) {
    if (!doc.contains(key)) continue;
    auto& arr = doc[key];
    if (!arr.is_array()) return scene_error(path, std::string(key) + " is not an array");
    for (std::size_t i = 0; i < arr.size(); ++i) {
      // EXT_meshopt_compression's fallback buffer has no data (the loader decodes the compressed
      // views instead): a 3-byte stand-in keeps tinygltf from looking for it.
      if (std::string(key) == "buffers" && arr[i].is_object() && !arr[i].contains("uri") &&
          arr[i].contains("extensions") && arr[i]["extensions"].is_object() &&
          arr[i]["extensions"].contains("EXT_meshopt_compression")) {
        arr[i]["uri"] = "data:application/octet-stream;base64,AAAA";
        arr[i]["byteLength"] = 3;
        rewritten = true;
        continue;
      }
      if (!arr[i].is_object() || !arr[i].contains("uri")) continue;
      if (!arr[i]["uri"].is_string()) return scene_error(path, std::string(key) + "[" + std::to_string(i) + "].uri is not a string");
      const std::string uri = arr[i]["uri"].get<std::string>();
      const std::string problem = detail::uri_problem(uri);
      if (!problem.empty()) {
        return scene_error(path, std::string(key) + "[" + std::to_string(i) + "].uri '" + uri + "' " + problem);
      }
    }
  }
  if (doc.contains("meshes") && doc["meshes"].is_array()) {
    for (auto& mesh : doc["meshes"]) {
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
      for (auto& prim : mesh["primitives"]) {
        if (prim.is_object() && prim.contains("extensions") && prim["extensions"].is_object() &&
            prim["extensions"].contains("KHR_draco_mesh_compression") && prim.contains("indices")) {
          prim.erase("indices");
          rewritten = true;
        }
      }
    }
  }
  return rewritten ? doc.dump() : text;
}

/// A .glb with its JSON chunk replaced (the BIN and any other chunks kept as they are).
std::vector<std::uint8_t> replace_glb_json(std::span<const std::uint8_t> glb, std::string json) {
  std::uint32_t old_length = 0;
  std::memcpy(&old_length, glb.data() + 12, 4);
  while (json.size() % 4 != 0) json.push_back(' ');
  std::vector<std::uint8_t> out(glb.begin(), glb.begin() + 12);
  const auto length = static_cast<std::uint32_t>(json.size());
  const std::uint32_t type = 0x4E4F534Au;
  out.insert(out.end(), reinterpret_cast<const std::uint8_t*>(&length), reinterpret_cast<const std::uint8_t*>(&length) + 4);
  out.insert(out.end(), reinterpret_cast<const std::uint8_t*>(&type), reinterpret_cast<const std::uint8_t*>(&type) + 4);
  out.insert(out.end(), json.begin(), json.end());
  out.insert(out.end(), glb.begin() + 20 + static_cast<std::ptrdiff_t>(old_length), glb.end());
  const auto total = static_cast<std::uint32_t>(out.size());
  std::memcpy(out.data() + 8, &total, 4);
  return out;
}

struct FsContext {
  std::filesystem::path root;  // canonical scene folder
  bool no_files = false;       // a scene from memory: no file may be read at all
  std::string refused;
  std::vector<std::string> missing;  // paths tinygltf looked for and did not find
};

// tinygltf joins folder and uri as text; "a/../b" must not need "a" to exist.
std::string normal_path(const std::string& p) { return std::filesystem::path(p).lexically_normal().string(); }

bool fs_exists(const std::string& p, void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  if (ctx->no_files) {
    if (ctx->refused.empty()) ctx->refused = p;
    return false;
  }
  std::error_code ec;
  const bool found = std::filesystem::is_regular_file(normal_path(p), ec);
  if (!found) ctx->missing.push_back(normal_path(p));
  return found;
}
std::string fs_expand(const std::string& p, void*) { return p; }
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& p, void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  if (ctx->no_files) {
    ctx->refused = p;
    if (err) *err += "file " + p + " cannot be read by a scene loaded from memory";
    return false;
  }
  std::error_code ec;
  const std::filesystem::path canon = std::filesystem::weakly_canonical(normal_path(p), ec);
  if (ec) {
    if (err) *err += "cannot resolve " + p;
    return false;
  }
  // Symbolic links may not lead out of the folder either.
  auto [root_end, unused] = std::mismatch(ctx->root.begin(), ctx->root.end(), canon.begin(), canon.end());
  (void)unused;
  if (root_end != ctx->root.end()) {
    ctx->refused = p;
    if (err) *err += "file " + p + " is outside the scene's folder";
    return false;
  }
  auto bytes = detail::read_file(canon.string());
  if (!bytes) {
    if (err) *err += bytes.error().message;
    return false;
  }
  *out = std::move(bytes.value());
  return true;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is disabled while loading";
  return false;
}

/// The loader proper. `folder` is the canonical folder the scene's files may be read from, or
/// nullptr for a scene in memory (only data: uris and the .glb BIN chunk).
Result<Scene> load_gltf_bytes(const std::string& path, std::span<const std::uint8_t> bytes,
                              const std::filesystem::path* folder, const LoadOptions& options) {
  bool binary = false;
  auto text = json_text(path, bytes, binary);
  if (!text) return text.error();
  auto pre = precheck_json(path, *text);
  if (!pre) return pre.error();
  std::vector<std::uint8_t> glb_rewritten;
  if (binary && *pre != *text) glb_rewritten = replace_glb_json(bytes, *pre);
  const std::span<const std::uint8_t> glb = glb_rewritten.empty() ? bytes : std::span<const std::uint8_t>(glb_rewritten);
  // tinygltf takes the size as an unsigned int.
  if (glb.size() > std::numeric_limits<unsigned int>::max()) return scene_error(path, "file is larger than 4 GiB");

  FsContext fs_ctx;
  if (folder) {
    fs_ctx.root = *folder;
  } else {
    fs_ctx.no_files = true;
  }
  tinygltf::FsCallbacks fs{&fs_exists, &fs_expand, &fs_read, &fs_write, &fs_ctx};
  tinygltf::TinyGLTF gltf;
  gltf.SetFsCallbacks(fs);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    const std::string base = fs_ctx.root.string();
    if (binary) {
      ok = gltf.LoadBinaryFromMemory(&model, &err, &warn, glb.data(), static_cast<unsigned int>(glb.size()), base);
    } else {
      ok = gltf.LoadASCIIFromString(&model, &err, &warn, pre->data(), static_cast<unsigned int>(pre->size()), base);
    }
  } catch (const std::exception& e) {
    return scene_error(path, std::string("glTF parsing failed: ") + e.what());
  } catch (...) {
    return scene_error(path, "glTF parsing failed");
  }
  if (!fs_ctx.refused.empty()) {
    if (fs_ctx.no_files) {
      return scene_error(path, "refers to the file " + fs_ctx.refused +
                                   " (a scene loaded from memory may only use data: uris and the .glb BIN chunk)");
    }
    return scene_error(path, "refers to " + fs_ctx.refused + ", outside the scene's folder");
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    std::string tried;
    for (const std::string& m : fs_ctx.missing) {
      if (m.find(fs_ctx.root.string()) == 0) tried += (tried.empty() ? "" : ", ") + m;
    }
    if (!tried.empty()) err += " (tried " + tried + ")";
    return scene_error(path, "glTF loading failed: " + (err.empty() ? std::string("unknown error") : err));
  }
  Result<Scene> scene = [&]() -> Result<Scene> {
    try {
      return detail::convert_model(path, model, options, folder);
    } catch (const std::exception& e) {
      return scene_error(path, std::string("glTF conversion failed: ") + e.what());
    }
  }();
  if (!scene) return scene.error();
  scene->source_path = path;
  scene->source_hash = XXH3_64bits(bytes.data(), bytes.size());
  return scene;
}

}  // namespace

Result<Scene> load_gltf(const std::string& path, const LoadOptions& options) {
  auto bytes = detail::read_file(path);
  if (!bytes) return bytes.error();
  std::error_code ec;
  const std::filesystem::path folder =
      std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec).parent_path(), ec);
  return load_gltf_bytes(path, *bytes, &folder, options);
}

Result<Scene> load_gltf_memory(std::span<const std::uint8_t> bytes, const std::string& name, const LoadOptions& options) {
  auto scene = load_gltf_bytes(name, bytes, nullptr, options);
  if (scene) scene->source_path.clear();
  return scene;
}

}  // namespace overcast::baker
