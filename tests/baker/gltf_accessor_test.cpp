// The shared glTF accessor reader and writer (<overcast/baker/gltf_accessor.hpp>) on hand-made
// models: byte strides, normalized integer types, sparse accessors, out-of-range accessors, and
// the writer's output read back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include <overcast/baker/gltf_accessor.hpp>

namespace {

using overcast::baker::ErrorCode;
using overcast::baker::gltf::AccessorReader;
using overcast::baker::gltf::add_accessor;
using overcast::baker::gltf::append_buffer_view;

const std::string kPath = "hand.gltf";

template <class T>
void put(std::vector<unsigned char>& bytes, std::size_t at, T v) {
  if (bytes.size() < at + sizeof(T)) bytes.resize(at + sizeof(T), 0xAB);
  std::memcpy(bytes.data() + at, &v, sizeof(T));
}

/// A model with one buffer of `bytes` and one bufferView over all of it (byteStride `stride`).
tinygltf::Model one_view(const std::vector<unsigned char>& bytes, int stride) {
  tinygltf::Model m;
  m.buffers.resize(1);
  m.buffers[0].data = bytes;
  tinygltf::BufferView bv;
  bv.buffer = 0;
  bv.byteOffset = 0;
  bv.byteLength = bytes.size();
  bv.byteStride = static_cast<std::size_t>(stride);
  m.bufferViews.push_back(bv);
  return m;
}

/// Appends an accessor through the shared writer, then places it `offset` bytes into its view.
void add(tinygltf::Model& m, int view, std::size_t offset, int ctype, int type, std::size_t count, bool normalized = false) {
  const int index = add_accessor(m, view, ctype, type, count);
  m.accessors[static_cast<std::size_t>(index)].byteOffset = offset;
  m.accessors[static_cast<std::size_t>(index)].normalized = normalized;
}

TEST(GltfAccessor, StridedFloatsSkipThePaddingAndHonourTheOffset) {
  // 5 VEC3 floats, 20 bytes apart, starting 8 bytes into the view; padding bytes are 0xAB.
  std::vector<unsigned char> bytes;
  for (std::size_t i = 0; i < 5; ++i) {
    for (std::size_t c = 0; c < 3; ++c) put(bytes, 8 + i * 20 + c * 4, static_cast<float>(10 * i + c) + 0.25f);
  }
  bytes.resize(8 + 4 * 20 + 12 + 8, 0xAB);  // the last element is followed by padding
  tinygltf::Model m = one_view(bytes, 20);
  add(m, 0, 8, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 5);
  AccessorReader reader(kPath, m);
  auto v = reader.view(0, "POSITION", {TINYGLTF_TYPE_VEC3});
  ASSERT_TRUE(v.ok()) << v.error().message;
  ASSERT_EQ(v->count, 5u);
  EXPECT_EQ(v->stride, 20u);
  for (std::size_t i = 0; i < 5; ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(v->component(i, c), static_cast<double>(10 * i) + c + 0.25) << i << " " << c;
  }
}

TEST(GltfAccessor, NormalizedIntegersFollowTheGltfFormulas) {
  // glTF 2.0: unsigned c / (2^n - 1); signed max(c / (2^(n-1) - 1), -1). Every value of the 8-bit
  // types, and the ends and the middle of the 16-bit ones.
  std::vector<unsigned char> u8, s8;
  for (int c = 0; c < 256; ++c) {
    u8.push_back(static_cast<unsigned char>(c));
    s8.push_back(static_cast<unsigned char>(c));
  }
  const std::vector<std::uint16_t> u16 = {0, 1, 32767, 65534, 65535};
  const std::vector<std::int16_t> s16 = {-32768, -32767, -1, 0, 1, 32767};
  struct Case {
    int ctype;
    std::vector<unsigned char> bytes;
    std::size_t count;
  };
  std::vector<Case> cases = {{TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, u8, 256}, {TINYGLTF_COMPONENT_TYPE_BYTE, s8, 256}};
  Case cu16{TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, {}, u16.size()};
  for (std::size_t i = 0; i < u16.size(); ++i) put(cu16.bytes, 2 * i, u16[i]);
  Case cs16{TINYGLTF_COMPONENT_TYPE_SHORT, {}, s16.size()};
  for (std::size_t i = 0; i < s16.size(); ++i) put(cs16.bytes, 2 * i, s16[i]);
  cases.push_back(cu16);
  cases.push_back(cs16);
  for (const Case& k : cases) {
    for (bool normalized : {true, false}) {
      tinygltf::Model m = one_view(k.bytes, 0);
      add(m, 0, 0, k.ctype, TINYGLTF_TYPE_SCALAR, k.count, normalized);
      AccessorReader reader(kPath, m);
      auto v = reader.view(0, "COLOR_0", {TINYGLTF_TYPE_SCALAR});
      ASSERT_TRUE(v.ok()) << v.error().message;
      for (std::size_t i = 0; i < k.count; ++i) {
        double raw = 0.0, scale = 1.0;
        bool is_signed = false;
        switch (k.ctype) {
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: raw = k.bytes[i], scale = 255.0; break;
          case TINYGLTF_COMPONENT_TYPE_BYTE: raw = static_cast<std::int8_t>(k.bytes[i]), scale = 127.0, is_signed = true; break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: raw = u16[i], scale = 65535.0; break;
          default: raw = s16[i], scale = 32767.0, is_signed = true; break;
        }
        const double want = !normalized ? raw : (is_signed ? std::max(raw / scale, -1.0) : raw / scale);
        EXPECT_DOUBLE_EQ(v->component(i, 0), want) << "ctype " << k.ctype << " element " << i << " normalized " << normalized;
      }
      if (normalized) {
        // The largest and smallest codes map to the ends of the range exactly.
        double lo = 2.0, hi = -2.0;
        for (std::size_t i = 0; i < k.count; ++i) {
          lo = std::min(lo, v->component(i, 0));
          hi = std::max(hi, v->component(i, 0));
        }
        EXPECT_EQ(hi, 1.0) << "ctype " << k.ctype;
        const bool is_signed = k.ctype == TINYGLTF_COMPONENT_TYPE_BYTE || k.ctype == TINYGLTF_COMPONENT_TYPE_SHORT;
        EXPECT_EQ(lo, is_signed ? -1.0 : 0.0) << "ctype " << k.ctype;
      }
    }
  }
}

TEST(GltfAccessor, IndicesReadEveryUnsignedWidth) {
  std::vector<unsigned char> bytes;
  const std::vector<std::uint32_t> want = {0, 7, 65535, 70000, 4294967295u};
  for (std::size_t i = 0; i < want.size(); ++i) put(bytes, 4 * i, want[i]);
  put(bytes, 20, std::uint16_t{65535});
  put(bytes, 22, std::uint16_t{3});
  put(bytes, 24, std::uint8_t{200});
  tinygltf::Model m = one_view(bytes, 0);
  add(m, 0, 0, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, 5);
  add(m, 0, 20, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, 2);
  add(m, 0, 24, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_SCALAR, 1);
  AccessorReader reader(kPath, m);
  auto u32 = reader.view(0, "indices", {TINYGLTF_TYPE_SCALAR});
  auto u16 = reader.view(1, "indices", {TINYGLTF_TYPE_SCALAR});
  auto u8 = reader.view(2, "indices", {TINYGLTF_TYPE_SCALAR});
  ASSERT_TRUE(u32.ok() && u16.ok() && u8.ok());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(u32->index(i), want[i]);
  EXPECT_EQ(u16->index(0), 65535u);
  EXPECT_EQ(u16->index(1), 3u);
  EXPECT_EQ(u8->index(0), 200u);
}

/// Sparse accessor: 6 VEC2 floats; elements 4 and 1 (in that order) replaced by (-i, 100 + i).
tinygltf::Model sparse_model(bool with_base) {
  std::vector<unsigned char> bytes;
  std::size_t at = 0;
  if (with_base) {
    for (std::size_t i = 0; i < 6; ++i) {
      put(bytes, 8 * i, static_cast<float>(i));
      put(bytes, 8 * i + 4, static_cast<float>(2 * i));
    }
    at = 48;
  }
  const std::size_t indices_at = at, values_at = at + 4;
  put(bytes, indices_at, std::uint16_t{4});
  put(bytes, indices_at + 2, std::uint16_t{1});
  for (std::size_t j = 0; j < 2; ++j) {
    const float i = j == 0 ? 4.0f : 1.0f;
    put(bytes, values_at + 8 * j, -i);
    put(bytes, values_at + 8 * j + 4, 100.0f + i);
  }
  tinygltf::Model m;
  m.buffers.resize(1);
  m.buffers[0].data = bytes;
  auto add_view = [&](std::size_t offset, std::size_t length) {
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = offset;
    bv.byteLength = length;
    m.bufferViews.push_back(bv);
    return static_cast<int>(m.bufferViews.size() - 1);
  };
  const int base = with_base ? add_view(0, 48) : -1;
  const int iv = add_view(indices_at, 4), vv = add_view(values_at, 16);
  add(m, base, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, 6);
  tinygltf::Accessor& a = m.accessors.back();
  a.sparse.isSparse = true;
  a.sparse.count = 2;
  a.sparse.indices.bufferView = iv;
  a.sparse.indices.byteOffset = 0;
  a.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  a.sparse.values.bufferView = vv;
  a.sparse.values.byteOffset = 0;
  return m;
}

TEST(GltfAccessor, SparseElementsReplaceTheBaseOrZeros) {
  for (bool with_base : {true, false}) {
    tinygltf::Model m = sparse_model(with_base);
    AccessorReader reader(kPath, m);
    auto v = reader.view(0, "TEXCOORD_0", {TINYGLTF_TYPE_VEC2});
    ASSERT_TRUE(v.ok()) << v.error().message;
    ASSERT_EQ(v->count, 6u);
    for (std::size_t i = 0; i < 6; ++i) {
      const double d = static_cast<double>(i);
      const bool replaced = i == 1 || i == 4;
      const double x = replaced ? -d : (with_base ? d : 0.0), y = replaced ? 100.0 + d : (with_base ? 2.0 * d : 0.0);
      EXPECT_EQ(v->component(i, 0), x) << "element " << i << " base " << with_base;
      EXPECT_EQ(v->component(i, 1), y) << "element " << i << " base " << with_base;
    }
  }
}

/// The error of reading accessor `index` of `m` as a `type` (empty when it reads).
std::string error_of(const tinygltf::Model& m, int index, int type) {
  AccessorReader reader(kPath, m);
  auto v = reader.view(index, "mesh 0 primitive 0 POSITION", {type});
  if (v.ok()) return "";
  EXPECT_EQ(v.error().code, ErrorCode::kBadInput);
  return v.error().message;
}

TEST(GltfAccessor, OutOfRangeAccessorsAreRefusedNamingTheAccessor) {
  std::vector<unsigned char> bytes(std::size_t{36} * 4, 0);
  const tinygltf::Model good = [&] {
    tinygltf::Model m = one_view(bytes, 0);
    add(m, 0, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 12);
    return m;
  }();
  ASSERT_EQ(error_of(good, 0, TINYGLTF_TYPE_VEC3), "");
  const std::string prefix = kPath + ": mesh 0 primitive 0 POSITION accessor ";
  auto expect = [&](const tinygltf::Model& m, const std::string& part, int index = 0, int type = TINYGLTF_TYPE_VEC3) {
    const std::string e = error_of(m, index, type);
    EXPECT_EQ(e.rfind(prefix + std::to_string(index), 0), 0u) << e;
    EXPECT_NE(e.find(part), std::string::npos) << e;
  };
  tinygltf::Model m = good;
  m.accessors[0].count = 13;  // one element past the view
  expect(m, "is out of range: needs 156 bytes of bufferView 0, which has 144");
  m = good;
  m.accessors[0].byteOffset = 4;  // the last element runs 4 bytes past
  expect(m, "is out of range");
  m = good;
  m.bufferViews[0].byteStride = 8;  // smaller than a VEC3 float
  expect(m, "byteStride smaller than its element");
  m = good;
  m.bufferViews[0].byteLength = 148;  // the view runs past the buffer
  expect(m, "bufferView 0 is out of range of buffer 0");
  m = good;
  m.accessors[0].type = TINYGLTF_TYPE_VEC2;  // not a type the caller takes
  expect(m, "unsupported type");
  m = good;
  m.accessors[0].count = 0;
  expect(m, "is empty");
  m = good;
  m.accessors[0].bufferView = 5;
  expect(m, "no valid bufferView (5)");
  expect(good, "does not exist", 3);
  // Sparse: an index past the count, and values past their view.
  tinygltf::Model s = sparse_model(true);
  s.accessors[0].count = 4;  // 4 of the base view's 6 VEC2 floats: sparse index 4 is past them
  expect(s, "sparse index 4 is out of range", 0, TINYGLTF_TYPE_VEC2);
  s = sparse_model(true);
  s.accessors[0].type = TINYGLTF_TYPE_VEC3;
  s.accessors[0].count = 2;  // 2 sparse VEC3 values need 24 bytes of a 16-byte view
  expect(s, "sparse indices or values are out of range");
}

TEST(GltfAccessor, WrittenAccessorsReadBackAligned) {
  tinygltf::Model m;
  m.buffers.resize(1);
  const std::vector<std::uint8_t> odd = {1, 2, 3};
  const std::vector<float> xyz = {1.5f, -2.0f, 3.25f, 4.0f, 5.0f, -6.5f};
  const int v0 = append_buffer_view(m, odd.data(), odd.size(), 0);
  const int v1 = append_buffer_view(m, xyz.data(), xyz.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  EXPECT_EQ(m.bufferViews[static_cast<std::size_t>(v1)].byteOffset % 4, 0u);
  EXPECT_EQ(m.bufferViews[static_cast<std::size_t>(v1)].target, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int a0 = add_accessor(m, v0, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_SCALAR, odd.size());
  const int a1 = add_accessor(m, v1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 2);
  AccessorReader reader(kPath, m);
  auto r0 = reader.view(a0, "bytes", {TINYGLTF_TYPE_SCALAR});
  auto r1 = reader.view(a1, "xyz", {TINYGLTF_TYPE_VEC3});
  ASSERT_TRUE(r0.ok() && r1.ok());
  for (std::size_t i = 0; i < odd.size(); ++i) EXPECT_EQ(r0->index(i), odd[i]);
  for (std::size_t i = 0; i < 2; ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(r1->component(i, c), static_cast<double>(xyz[i * 3 + static_cast<std::size_t>(c)]));
  }
}

}  // namespace
