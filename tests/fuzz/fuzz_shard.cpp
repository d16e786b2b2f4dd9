// Shard files (spec/shard.md) from memory: baker::read_shard_memory, and for a file it accepts,
// check_shards of it alone and the write-back (shard_file_bytes) that must read again to the same
// bytes; a complete set (a 0/1 shard) must merge. Each input runs twice: as it is, and repaired
// (ovc_fixup.hpp) so that hashes and checksum match.
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include <overcast/baker/shard.hpp>
#include "ovc_fixup.hpp"

namespace {

using namespace overcast;

void exercise(std::span<const std::byte> bytes) {
  auto shard = baker::read_shard_memory(bytes);
  if (!shard) return;
  auto written = baker::shard_file_bytes(*shard);
  OVERCAST_FUZZ_CHECK(written.ok());
  auto again = baker::read_shard_memory(*written);
  OVERCAST_FUZZ_CHECK(again.ok());
  auto twice = baker::shard_file_bytes(*again);
  OVERCAST_FUZZ_CHECK(twice.ok() && *twice == *written);
  const std::vector<std::string> names = {"fuzz.ovcs"};
  if (baker::check_shards(std::span<const baker::ShardData>(&*shard, 1), names).ok()) {
    OVERCAST_FUZZ_CHECK(baker::merge_shards(std::span<const baker::ShardData>(&*shard, 1)).ok());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return overcast::fuzz::exercise_as_is_and_repaired(data, size, exercise);
}
