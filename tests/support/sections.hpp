// Helpers for tests that edit a container's sections before writing it (format::bake_sections
// output): find one section by type.
#pragma once

#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include <overcast/format/container.hpp>

namespace overcast::test {

/// The section of `type` in `sections`; a test failure (and the first section) when there is none.
inline format::SectionInput& section_of(std::vector<format::SectionInput>& sections, format::SectionType type) {
  for (auto& s : sections) {
    if (s.type == static_cast<std::uint32_t>(type)) return s;
  }
  ADD_FAILURE() << "no section of type " << static_cast<std::uint32_t>(type);
  return sections.front();
}

}  // namespace overcast::test
