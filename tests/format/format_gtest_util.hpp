// What the format gtests share on top of format_test_util.hpp (which the golden-file generator,
// built without GoogleTest, includes too): bakes written to and read back from container bytes,
// a test failure naming the error where that fails.
#pragma once

#include <optional>

#include <gtest/gtest.h>

#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include "format_test_util.hpp"

namespace overcast::format::testing {

/// `d` as container bytes (no bytes where it cannot be written).
inline Bytes bake_bytes(const BakeData& d, const BakeWriteOptions& o = {}) {
  auto s = bake_sections(d, o);
  EXPECT_TRUE(s) << (s ? "" : to_string(s.error()));
  if (!s) return {};
  return must(write_container(s.value(), o.container));
}

/// The bake read back from the container bytes `b` (nothing where they do not open or read).
inline std::optional<BakeData> read_back(const Bytes& b) {
  auto c = Container::from_memory(b);
  EXPECT_TRUE(c) << (c ? "" : to_string(c.error()));
  if (!c) return std::nullopt;
  auto back = read_bake(c.value());
  EXPECT_TRUE(back) << (back ? "" : to_string(back.error()));
  if (!back) return std::nullopt;
  return std::move(back).value();
}

}  // namespace overcast::format::testing
