// Writes the golden files of tests/golden/<major>.<minor>/ and their manifest. Run once per format
// version and commit the bytes; golden_test.cpp reads the committed files, never this program.
//   build/tests/format/format_golden_gen tests/golden/1.0   (or tests/golden/1.1, 1.2, 1.3)
// The folder's name picks the version: 1.0 files are the sample bake written as 1.0; 1.1 files
// carry the 1.1 sample (with mesh_lighting) and add the cases of what 1.1 adds; 1.2 files the 1.2
// sample (version-2 vertex records) and the cases of record versions; 1.3 files the 1.3 sample
// (version-2 occlusion records) and the cases of its record versions.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "format_test_util.hpp"
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>

using namespace overcast::format;
using overcast::format::testing::Bytes;
using overcast::format::testing::get;
using overcast::format::testing::put;

namespace {

std::string g_dir;
std::ofstream g_manifest;

void emit(const std::string& name, const Bytes& b, const std::string& expect, const std::string& why) {
  std::ofstream f(g_dir + "/" + name, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  g_manifest << name << ' ' << expect << "  # " << why << '\n';
}

std::uint16_t g_minor = 0;

Bytes bake(const BakeData& d, bool compress) {
  BakeWriteOptions o;
  o.container.version_minor = g_minor;
  o.compress_records = compress;
  o.compress_authoring = compress;
  return testing::must(write_container(bake_sections(d, o).value(), o.container));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: format_golden_gen OUTPUT_DIR\n");
    return 2;
  }
  g_dir = argv[1];
  const std::string version = std::filesystem::path(g_dir).filename().string();
  if (version != "1.0" && version != "1.1" && version != "1.2" && version != "1.3") {
    std::fprintf(stderr, "format_golden_gen: the output folder must be named 1.0, 1.1, 1.2 or 1.3\n");
    return 2;
  }
  g_minor = version == "1.3" ? 3 : version == "1.2" ? 2 : version == "1.1" ? 1 : 0;
  auto sample = [&](bool authoring) {
    return g_minor >= 3   ? testing::sample_bake_13(authoring)
           : g_minor == 2 ? testing::sample_bake_12(authoring)
           : g_minor == 1 ? testing::sample_bake_11(authoring)
                          : testing::sample_bake(authoring);
  };
  g_manifest.open(g_dir + "/manifest.txt");
  g_manifest << "# file expected-result  # what it exercises (spec/container.md " << version
             << "). valid = must decode to\n# format_test_util.hpp's sample_bake"
             << (g_minor >= 3 ? "_13" : g_minor == 2 ? "_12" : g_minor == 1 ? "_11" : "")
             << " (authoring included unless the name says noauth).\n";
  const Bytes plain = bake(sample(false), false);
  emit("valid_plain_noauth.ovc", plain, "valid", "every core section, uncompressed");
  const Bytes zstd = bake(sample(true), true);
  emit("valid_zstd.ovc", zstd, "valid", "every section kind, records and authoring zstd-compressed");

  if (g_minor >= 1) {
    const std::uint32_t k = testing::entry_of_type(plain, 260);
    {
      Bytes b = plain;
      put<std::uint32_t>(b, get<std::uint64_t>(b, testing::entry_at(b, k) + 32) + 4, 2);
      testing::reseal_section(b, k);
      emit("fail_mesh_lighting_value.ovc", b, "OVC0011", "mesh 1 has mesh_lighting 2 (known: 0, 1)");
    }
    {
      // The writer refuses this, so a valid file's entry is cut to two records (8 bytes).
      Bytes b = plain;
      const std::size_t e = testing::entry_at(b, k);
      put<std::uint64_t>(b, e + 24, 2);
      put<std::uint64_t>(b, e + 40, 8);
      put<std::uint64_t>(b, e + 48, 8);
      testing::reseal_section(b, k);
      emit("fail_mesh_lighting_count.ovc", b, "OVC0011", "mesh_lighting holds 2 records for 3 meshes");
    }
  }
  if (g_minor >= 2) {
    {
      Bytes b = plain;
      put<std::uint32_t>(b, testing::entry_at(b, testing::entry_of_type(b, 6)) + 12, 3);
      testing::reseal_header(b);
      emit("fail_vertex_record_version.ovc", b, "OVC0011", "vertex_luminance record_version 3 (known: 1, 2)");
    }
    {
      Bytes b = zstd;
      put<std::uint32_t>(b, testing::entry_at(b, testing::entry_of_type(b, 259)) + 12, 1);
      testing::reseal_header(b);
      emit("fail_authoring_vertex_version.ovc", b, "OVC0011",
           "authoring_vertex record_version 1 but vertex_luminance's is 2");
    }
  }
  if (g_minor >= 3) {
    {
      Bytes b = plain;
      put<std::uint32_t>(b, testing::entry_at(b, testing::entry_of_type(b, 4)) + 12, 3);
      testing::reseal_header(b);
      emit("fail_occlusion_record_version.ovc", b, "OVC0011", "probe_occlusion record_version 3 (known: 1, 2)");
    }
    {
      Bytes b = zstd;
      put<std::uint32_t>(b, testing::entry_at(b, testing::entry_of_type(b, 258)) + 12, 1);
      testing::reseal_header(b);
      emit("fail_authoring_occlusion_version.ovc", b, "OVC0011",
           "authoring_occlusion record_version 1 but probe_occlusion's is 2");
    }
  }
  if (g_minor == 0) {  // A newer minor with an unknown optional section: must still decode.
    BakeData d = testing::sample_bake(false);
    SectionInput u;
    u.type = 4000;
    u.flags = 0;
    u.record_size = 4;
    u.record_count = 3;
    for (int i = 0; i < 12; ++i) u.data.push_back(std::byte(static_cast<unsigned char>(0xA0 + i)));
    d.unknown_optional.push_back(u);
    BakeWriteOptions o;
    o.container.version_minor = 3;
    emit("valid_minor3_unknown_optional_noauth.ovc", testing::must(write_container(bake_sections(d, o).value(), o.container)),
         "valid", "version 1.3 with an unknown optional section (type 4000) to skip");
  }
  {
    Bytes b = plain;
    b.erase(b.begin() + 4);
    emit("fail_text_mode.ovc", b, "OVC0003", "CRLF converted to LF in the identifier");
  }
  emit("fail_truncated.ovc", Bytes(plain.begin(), plain.end() - 4096), "OVC0002", "last page cut off");
  {
    Bytes b = plain;
    put<std::uint16_t>(b, 8, 2);
    testing::reseal_header(b);
    emit("fail_major2.ovc", b, "OVC0004", "major version 2");
  }
  {
    Bytes b = plain;
    b[50] ^= std::byte{1};
    emit("fail_checksum.ovc", b, "OVC0006", "reserved header byte changed, checksum stale");
  }
  {
    Bytes b = plain;
    const std::size_t e = testing::entry_at(b, 3);
    put<std::uint64_t>(b, e + 32, get<std::uint64_t>(b, e + 32) + 16);
    testing::reseal_header(b);
    emit("fail_misaligned.ovc", b, "OVC0007", "section 3 offset not a multiple of 4096");
  }
  {
    Bytes b = plain;
    const std::size_t e = testing::entry_at(b, 6);
    put<std::uint32_t>(b, e, 77);  // streaming_index becomes an unknown required type
    testing::reseal_header(b);
    emit("fail_unknown_required.ovc", b, "OVC0008", "unknown section type 77 flagged required");
  }
  {
    Bytes b = plain;
    b[get<std::uint64_t>(b, testing::entry_at(b, 2) + 32) + 7] ^= std::byte{0x10};
    emit("fail_hash.ovc", b, "OVC0009", "one probe_sh byte changed");
  }
  {
    Bytes b = zstd;
    const std::uint32_t k = testing::entry_of_type(b, 3);
    const std::size_t e = testing::entry_at(b, k);
    put<std::uint64_t>(b, e + 48, get<std::uint64_t>(b, e + 48) + 24);  // declared frame size now disagrees
    put<std::uint64_t>(b, e + 24, get<std::uint64_t>(b, e + 24) + 1);
    testing::reseal_header(b);
    emit("fail_zstd_size.ovc", b, "OVC0010", "probe_sh decoded_size differs from the frame's content size");
  }
  {
    Bytes b = plain;
    const std::uint32_t k = testing::entry_of_type(b, 3);
    put<std::uint64_t>(b, testing::entry_at(b, k) + 24, 23);
    testing::reseal_header(b);
    emit("fail_content.ovc", b, "OVC0011", "probe_sh record_count 23 does not match its 24 records");
  }
  {
    Bytes b = plain;
    b[4096 - 1] = std::byte{1};
    emit("fail_padding.ovc", b, "OVC0015", "non-zero byte before the first section");
  }
  return 0;
}
