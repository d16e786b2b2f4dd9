// Memory limits of `overcast bake --max-memory`: the argument's syntax and the default cap.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <overcast/format/result.hpp>

namespace overcast::tools {

/// Parses a --max-memory value: what parse_byte_size accepts ("512MiB", "1.5 GB", "4096"), and
/// also a single binary suffix letter K, M, G or T ("512M" = 512 MiB, "8g" = 8 GiB). "0" means
/// no limit. Errors name the text.
format::Result<std::uint64_t> parse_memory_size(std::string_view text);

struct MemoryCap {
  std::uint64_t bytes = 0;  ///< 0: no limit known
  std::string source;       ///< for messages: "50% of 15.6 GiB of physical memory", "--max-memory"
};

/// Share of the machine's memory a bake may plan to use by default.
inline constexpr double kDefaultMemoryShare = 0.5;

/// The default cap: kDefaultMemoryShare of the physical memory, or of the cgroup's memory limit
/// (cgroup v2 memory.max, v1 memory.limit_in_bytes) when that is lower.
MemoryCap default_memory_cap();

/// The cap for `physical` bytes of memory and a cgroup limit (0: none), as default_memory_cap()
/// computes it from the machine's figures.
MemoryCap memory_cap_for(std::uint64_t physical, std::uint64_t cgroup_limit);

}  // namespace overcast::tools
