// Private helpers: numbers and indices from tinygltf JSON values (extensions), checked.
#pragma once

#include <cmath>

#include <tiny_gltf.h>

namespace overcast::baker::detail {

inline double value_number(const tinygltf::Value& obj, const char* key, double fallback) {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  const tinygltf::Value& v = obj.Get(key);
  if (!v.IsNumber()) return fallback;
  const double d = v.GetNumberAsDouble();
  return std::isfinite(d) ? d : fallback;
}

/// A JSON number as an int index: -1 when it is not a number, not whole or out of int range
/// (tinygltf's GetNumberAsInt casts any double, undefined behaviour when it does not fit).
inline int value_index(const tinygltf::Value& v) {
  if (!v.IsNumber()) return -1;
  const double d = v.GetNumberAsDouble();
  if (!(d >= -1.0 && d <= 2147483647.0) || d != std::floor(d)) return -1;
  return static_cast<int>(d);
}

inline int value_index(const tinygltf::Value& obj, const char* key, int fallback) {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  return value_index(obj.Get(key));
}

/// Component k of the numeric array obj[key], or fallback.
inline double value_array(const tinygltf::Value& obj, const char* key, int k, double fallback) {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  const tinygltf::Value& a = obj.Get(key);
  if (!a.IsArray() || static_cast<int>(a.ArrayLen()) <= k || !a.Get(k).IsNumber()) return fallback;
  const double d = a.Get(k).GetNumberAsDouble();
  return std::isfinite(d) ? d : fallback;
}

}  // namespace overcast::baker::detail
