#include "tools_memory.hpp"

#include <unistd.h>

#include <cctype>
#include <fstream>
#include <string>

#include "tools_budget.hpp"

namespace overcast::tools {

format::Result<std::uint64_t> parse_memory_size(std::string_view text) {
  auto r = parse_byte_size(text);  // "512M" is binary there, as for every byte option
  if (!r) return format::Error{r.error().code, 0, "--max-memory: " + r.error().message + " (e.g. 512M, 8G, 2GiB; 0: no limit)"};
  return r;
}

namespace {

std::uint64_t read_limit(const char* path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word.empty() || !std::isdigit(static_cast<unsigned char>(word[0]))) return 0;  // "max", unreadable
  std::uint64_t v = 0;
  for (char c : word) {
    if (!std::isdigit(static_cast<unsigned char>(c))) break;
    if (v > (UINT64_MAX - 9) / 10) return 0;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return v;
}

}  // namespace

MemoryCap memory_cap_for(std::uint64_t physical, std::uint64_t cgroup_limit) {
  MemoryCap cap;
  std::uint64_t base = physical;
  std::string what = "physical memory";
  if (cgroup_limit > 0 && (physical == 0 || cgroup_limit < physical)) {
    base = cgroup_limit;
    what = "the cgroup's memory limit";
  }
  if (base == 0) return cap;
  cap.bytes = static_cast<std::uint64_t>(static_cast<double>(base) * kDefaultMemoryShare);
  cap.source = std::to_string(static_cast<int>(kDefaultMemoryShare * 100.0)) + "% of " + format_bytes(base) + " of " + what;
  return cap;
}

MemoryCap default_memory_cap() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGE_SIZE);
  const std::uint64_t physical = pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) : 0;
  std::uint64_t cgroup = read_limit("/sys/fs/cgroup/memory.max");
  if (cgroup == 0) cgroup = read_limit("/sys/fs/cgroup/memory/memory.limit_in_bytes");
  return memory_cap_for(physical, cgroup);
}

}  // namespace overcast::tools
