#include "e2e_support.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "overcast/codec/probe_record.hpp"
#include "overcast/codec/vertex_luminance.hpp"

namespace overcast::clitest {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

nlohmann::json RunResult::json() const {
  auto j = nlohmann::json::parse(out, nullptr, false);
  if (j.is_discarded()) {
    ADD_FAILURE() << "stdout is not JSON:\n" << out << "\nstderr:\n" << err;
    return nullptr;
  }
  return j;
}

RunResult run_overcast(const std::string& args) {
  static int counter = 0;
  const std::string base = ::testing::TempDir() + "overcast_run_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const std::string cmd = std::string(OVERCAST_BINARY_DIR) + "/bin/overcast " + args + " > " + quote(base + ".out") +
                          " 2> " + quote(base + ".err") + " < /dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  r.out = read_text(base + ".out");
  r.err = read_text(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

std::string scratch_dir(const std::string& name) {
  // The pid keeps tests of one suite apart when ctest runs them in parallel processes.
  const std::string dir = ::testing::TempDir() + "overcast_cli_" + name + "_" + std::to_string(::getpid()) + "/";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool exists(const std::string& path) { return std::filesystem::exists(path); }

std::uint64_t file_size(const std::string& path) {
  std::error_code ec;
  const auto s = std::filesystem::file_size(path, ec);
  return ec ? 0 : s;
}

format::BakeData row_of_cells(std::uint32_t cells, float pitch, std::uint32_t probes_per_cell,
                              std::uint32_t meshes_per_cell, std::uint32_t vertices_per_mesh, bool occlusion) {
  format::BakeData d;
  d.metadata_json = R"({"fixture":"row_of_cells"})";
  d.layout.kind = static_cast<std::uint32_t>(format::ProbeLayoutKind::kExplicit);
  d.layout.occlusion_max_distance = occlusion ? 4.0f : 0.0f;
  codec::Sh3Rgb sky;
  sky.c[0] = glm::vec3(3.544908f);
  d.streaming.cell_size = pitch;
  for (std::uint32_t c = 0; c < cells; ++c) {
    format::StreamingCell cell;
    cell.coord[0] = static_cast<std::int32_t>(c);
    cell.first_probe = c * probes_per_cell;
    cell.probe_count = probes_per_cell;
    cell.first_mesh = c * meshes_per_cell;
    cell.mesh_count = meshes_per_cell;
    cell.first_vertex = std::uint64_t{c} * meshes_per_cell * vertices_per_mesh;
    cell.vertex_count = std::uint64_t{meshes_per_cell} * vertices_per_mesh;
    const float x0 = static_cast<float>(c) * pitch;
    cell.bounds_min[0] = x0;
    cell.bounds_max[0] = x0 + 1.0f;
    cell.bounds_max[1] = 1.0f;
    cell.bounds_max[2] = 1.0f;
    for (std::uint32_t p = 0; p < probes_per_cell; ++p) {
      format::ProbePosition pos;
      pos.position[0] = x0 + static_cast<float>(p) / static_cast<float>(std::max(probes_per_cell, 1u));
      pos.position[1] = 0.5f;
      pos.position[2] = 0.5f;
      d.probes.push_back(pos);
      d.probe_sh.push_back(codec::encode_probe_sh(sky));
      if (occlusion) d.occlusion.push_back(codec::OcclusionRecord{0x0123456789abcdefull});
    }
    for (std::uint32_t m = 0; m < meshes_per_cell; ++m) {
      format::MeshEntry e;
      e.gltf_node = c * meshes_per_cell + m;
      e.gltf_mesh = e.gltf_node;
      e.vertex_count = vertices_per_mesh;
      e.first_vertex = d.vertices.size();
      e.cell = c;
      d.meshes.push_back(e);
      for (std::uint32_t v = 0; v < vertices_per_mesh; ++v) {
        d.vertices.push_back(codec::encode_vertex_luminance({1.0f, 0.5f}));
      }
    }
    d.cells.push_back(cell);
  }
  return d;
}

RowBytes row_bytes(std::uint32_t cells, std::uint32_t probes_per_cell, std::uint32_t meshes_per_cell,
                   std::uint32_t vertices_per_mesh, bool occlusion, std::uint64_t index_bytes_per_probe,
                   std::uint64_t atlas_bytes) {
  RowBytes b;
  b.per_cell = std::uint64_t{probes_per_cell} * (16 + 24 + (occlusion ? 8 : 0) + index_bytes_per_probe) +
               std::uint64_t{meshes_per_cell} * 32 + std::uint64_t{meshes_per_cell} * vertices_per_mesh * 4;
  b.fixed = 64 + 32 + std::uint64_t{cells} * 72 + atlas_bytes;
  b.total = b.fixed + cells * b.per_cell;
  return b;
}

}  // namespace overcast::clitest
