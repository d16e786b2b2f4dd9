// Writes the regression inputs too big to check in (tests/fuzz/README.md), one folder per fuzz
// target under OUTPUT_DIR: the hostile files of issue 12, at the sizes they were reported at.
//   JSON nested 100k levels deep (200 KB) as a budget, as an interchange file's format and version
//   and as probe positions; a glTF nesting 20k levels in its extras (40 KB); containers whose
//   probe_sh section is a zstd frame claiming 512 MiB, 4 GiB and 32 GiB, holding 150 KiB - 1 MiB.
// The fuzz.<target> tests run them after the checked-in corpus; tools/fuzz.sh adds them to the
// fuzzers' inputs.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include "nested_json.hpp"
#include "zstd_frames.hpp"

namespace fs = std::filesystem;
using namespace overcast;

namespace {

bool g_ok = true;

void write(const fs::path& dir, const std::string& name, const void* data, std::size_t size) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::ofstream f(dir / name, std::ios::binary | std::ios::trunc);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!f) {
    std::fprintf(stderr, "fuzz_gen_regressions: cannot write %s\n", (dir / name).c_str());
    g_ok = false;
  }
}
void write(const fs::path& dir, const std::string& name, const std::string& text) {
  write(dir, name, text.data(), text.size());
}

using overcast::test::nested_arrays;
using overcast::test::triangle_gltf_with_extras;

// Two cells of four probes, one mesh of eight vertices each: the smallest bake with every core
// section (occlusion left out, as in a bake without it).
format::BakeData small_bake() {
  format::BakeData d;
  d.metadata_json = R"({"fixture":"fuzz_gen_regressions"})";
  d.layout.kind = static_cast<std::uint32_t>(format::ProbeLayoutKind::kExplicit);
  d.streaming.cell_size = 10.0f;
  codec::Sh3Rgb sky;
  sky.c[0] = glm::vec3(3.5f);
  for (std::uint32_t c = 0; c < 2; ++c) {
    format::StreamingCell cell;
    cell.coord[0] = static_cast<std::int32_t>(c);
    cell.first_probe = c * 4;
    cell.probe_count = 4;
    cell.first_mesh = c;
    cell.mesh_count = 1;
    cell.first_vertex = std::uint64_t{c} * 8;
    cell.vertex_count = 8;
    const float x0 = 10.0f * static_cast<float>(c);
    cell.bounds_min[0] = x0;
    cell.bounds_max[0] = x0 + 1.0f;
    cell.bounds_max[1] = 1.0f;
    cell.bounds_max[2] = 1.0f;
    for (std::uint32_t p = 0; p < 4; ++p) {
      format::ProbePosition pos;
      pos.position[0] = x0 + 0.25f * static_cast<float>(p);
      pos.position[1] = 0.5f;
      pos.position[2] = 0.5f;
      d.probes.push_back(pos);
      d.probe_sh.push_back(codec::encode_probe_sh(sky));
    }
    format::MeshEntry e;
    e.gltf_node = c;
    e.gltf_mesh = c;
    e.vertex_count = 8;
    e.first_vertex = d.vertices.size();
    e.cell = c;
    d.meshes.push_back(e);
    for (int v = 0; v < 8; ++v) d.vertices.push_back(codec::encode_vertex_luminance({1.0f, 0.5f}));
    d.cells.push_back(cell);
  }
  return d;
}

// The small bake with its probe_sh section replaced by a lying frame, written with correct
// hashes and checksum (only the decoded size is a lie).
std::vector<std::byte> lying_bake(std::uint64_t claimed, std::size_t payload) {
  auto sections = format::bake_sections(small_bake());
  if (!sections) {
    std::fprintf(stderr, "fuzz_gen_regressions: %s\n", sections.error().message.c_str());
    g_ok = false;
    return {};
  }
  overcast::test::replace_with_lying_frame(*sections, format::SectionType::kProbeSh, claimed,
                                           payload);
  auto bytes = format::write_container(*sections);
  if (!bytes) {
    std::fprintf(stderr, "fuzz_gen_regressions: %s\n", bytes.error().message.c_str());
    g_ok = false;
    return {};
  }
  return *bytes;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_gen_regressions OUTPUT_DIR\n");
    return 2;
  }
  const fs::path out(argv[1]);
  const std::string deep = nested_arrays(100000);  // 200 KB, as reported
  write(out / "budget_json", "nested_100k_total.json", R"({"total": )" + deep + "}");
  write(out / "budget_json", "nested_100k_preset.json", R"({"preset": )" + deep + "}");
  write(out / "interchange_json", "nested_100k_format.json", R"({"format": )" + deep + R"(, "probes": []})");
  write(out / "interchange_json", "nested_100k_version.json", R"({"version": )" + deep + R"(, "probes": []})");
  write(out / "probe_positions", "nested_100k.json", R"({"probes": )" + deep + "}");
  // A valid one-triangle glTF with 20k levels of arrays in its extras (40 KB).
  write(out / "gltf", "extras_nested_20k.gltf", triangle_gltf_with_extras(nested_arrays(20000)));
  constexpr std::uint64_t kMiB = std::uint64_t{1} << 20;
  struct Lie { const char* name; std::uint64_t claimed; std::size_t payload; };
  constexpr std::size_t kKiB = 1024;
  for (const Lie& l : {Lie{"zstd_claims_512mib.ovc", 512 * kMiB, 150 * kKiB},
                       Lie{"zstd_claims_4gib.ovc", 4096 * kMiB, 160 * kKiB},
                       Lie{"zstd_claims_32gib.ovc", 32768 * kMiB, 1024 * kKiB},
                       Lie{"zstd_claims_128mib.ovc", 128 * kMiB, 4 * kKiB}}) {
    const std::vector<std::byte> b = lying_bake(l.claimed, l.payload);
    for (const char* target : {"container", "world"}) write(out / target, l.name, b.data(), b.size());
  }
  return g_ok ? 0 : 1;
}
