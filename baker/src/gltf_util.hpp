// Private helpers shared by the glTF loader and saver.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <overcast/baker/scene.hpp>
#include <overcast/format/result.hpp>

namespace tinygltf {
class Model;
}

namespace overcast::baker::detail {

inline Error scene_error(const std::string& path, const std::string& what) {
  return Error{ErrorCode::kBadInput, path + ": " + what};
}

/// Reads a whole file (kIo with the path on failure).
Result<std::vector<std::uint8_t>> read_file(const std::string& path);

/// Why `uri` may not be used by a scene in its folder ("" when it is fine): absolute paths,
/// remote schemes and `..` components that climb above the folder are refused. data: is fine.
std::string uri_problem(const std::string& uri);

/// Percent-decoding of a URI reference ("%2E" -> ".").
std::string percent_decode(const std::string& uri);

/// The scene of a loaded model (gltf_convert.cpp); errors name `path`. `folder` is the scene's
/// folder (nullptr for a scene in memory), for naming the files that were tried.
Result<Scene> convert_model(const std::string& path, const tinygltf::Model& model, const LoadOptions& options,
                                    const std::filesystem::path* folder);

}  // namespace overcast::baker::detail
