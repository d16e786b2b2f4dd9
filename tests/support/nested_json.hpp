// JSON nested deep, the hostile input of every parser of outside JSON: the CLI tests, the unit
// tests of the parsers and the fuzz regression generator build it the same way.
#pragma once

#include <cstddef>
#include <string>

namespace overcast::test {

/// `depth` nested empty arrays: [[[...]]].
inline std::string nested_arrays(std::size_t depth) {
  return std::string(depth, '[') + std::string(depth, ']');
}

/// A valid one-triangle glTF whose root "extras" is the JSON text `extras`: only what `extras`
/// holds can be the reason a loader refuses it.
inline std::string triangle_gltf_with_extras(const std::string& extras) {
  return R"({"asset": {"version": "2.0"},
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0, "extras": )" +
         extras + "}";
}

}  // namespace overcast::test
