// overcast generate city --blocks X,Z [--seed S] -o CITY.gltf [--json]: writes the procedural city
// district of scenes::city (scenes/include/overcast/scenes/city.hpp) as glTF (atomically, with
// baker::save_gltf; .glb when the name ends in .glb). Exit 0 ok, 1 I/O failure writing, 2 bad
// arguments. The same options write the same bytes.
#include <filesystem>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "exit_codes.hpp"
#include <overcast/baker/scene.hpp>
#include <overcast/scenes/city.hpp>

namespace overcast::cli {
namespace {

constexpr std::uint32_t kMaxBlocks = 64;  // per axis: 64 x 64 blocks is ~60 M vertices

struct CityArgs {
  std::vector<std::uint32_t> blocks{2, 2};
  std::uint64_t seed = 1;
  std::uint32_t min_storeys = 2, max_storeys = 4;
  bool no_windows = false;
  std::string output;
  bool json = false;
};

int run_city(const CityArgs& a) {
  constexpr const char* kCmd = "generate city";
  if (a.min_storeys > a.max_storeys) {
    print_error(kCmd, "--min-storeys " + std::to_string(a.min_storeys) + " is above --max-storeys " +
                          std::to_string(a.max_storeys));
    return kExitBadInput;
  }
  scenes::CityOptions o;
  o.blocks_x = a.blocks[0];
  o.blocks_z = a.blocks[1];
  o.seed = a.seed;
  o.min_storeys = a.min_storeys;
  o.max_storeys = a.max_storeys;
  o.windows = !a.no_windows;
  const scenes::City c = scenes::make_city(o);
  const auto ext = std::filesystem::path(a.output).extension().string();
  const bool binary = ext == ".glb" || ext == ".GLB";
  if (auto w = baker::save_gltf(c.scene, a.output, {.binary = binary}); !w) {
    const std::string message = a.output + ": " + error_text(w.error());
    print_error(kCmd, message);
    if (a.json) {
      nlohmann::ordered_json j;
      j["error"] = message;
      j["output"] = nullptr;
      std::cout << j.dump(2) << '\n';
    }
    return exit_code(w.error().code, Stage::kWriting);
  }
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(a.output, ec);
  std::size_t rooms = 0, windows = 0, arcades = 0;
  for (const auto& b : c.layout.buildings) {
    rooms += b.room_centres.size();
    windows += b.windows.size();
    arcades += b.arcade;
  }
  if (a.json) {
    nlohmann::ordered_json j;
    j["output"] = a.output;
    j["blocks"] = {o.blocks_x, o.blocks_z};
    j["seed"] = o.seed;
    j["buildings"] = c.layout.buildings.size();
    j["rooms"] = rooms;
    j["windows"] = windows;
    j["arcades"] = arcades;
    j["meshes"] = c.scene.meshes.size();
    j["vertices"] = c.scene.vertex_count();
    j["triangles"] = c.scene.triangle_count();
    j["bounds_min"] = {c.layout.lo.x, c.layout.lo.y, c.layout.lo.z};
    j["bounds_max"] = {c.layout.hi.x, c.layout.hi.y, c.layout.hi.z};
    j["bytes"] = ec ? 0 : bytes;
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << a.output << ": city of " << o.blocks_x << " x " << o.blocks_z << " blocks (seed " << o.seed << "), "
              << c.layout.buildings.size() << " buildings, " << rooms << " rooms, " << arcades << " arcades; "
              << c.scene.meshes.size() << " meshes, " << c.scene.vertex_count() << " vertices, "
              << c.scene.triangle_count() << " triangles; " << c.layout.hi.x << " x " << c.layout.hi.z << " m\n";
  }
  return kExitOk;
}

}  // namespace

void register_generate(CLI::App& app, CommandContext& ctx) {
  CLI::App* gen = app.add_subcommand("generate", "Write a procedural level as glTF");
  gen->require_subcommand(1);
  auto [sub, a] = add_command(*gen, ctx, "city",
                              "A city district: streets, closed buildings with rooms and windows, arcades", run_city);
  sub->add_option("--blocks", a->blocks, "city blocks along X and Z (48 m each, street included)")
      ->delimiter(',')
      ->expected(2)
      ->type_name("X,Z")
      ->check(CLI::Range(1u, kMaxBlocks))
      ->capture_default_str();
  sub->add_option("--seed", a->seed, "layout variation (the same options write the same bytes)")->capture_default_str();
  sub->add_option("--min-storeys", a->min_storeys, "fewest storeys per building")->capture_default_str()->check(CLI::Range(1u, 40u));
  sub->add_option("--max-storeys", a->max_storeys, "most storeys per building")->capture_default_str()->check(CLI::Range(1u, 40u));
  sub->add_flag("--no-windows", a->no_windows, "solid walls where the windows would be (sealed buildings)");
  sub->add_option("-o,--output", a->output, "the .gltf (or .glb) file to write")->required();
  add_json_flag(*sub, a->json,
                "print a JSON summary (output, blocks, seed, buildings, rooms, windows, arcades, meshes, vertices, "
                "triangles, bounds_min, bounds_max, bytes; on failure error and output null)");
  sub->footer("Exit codes: 0 ok, 1 I/O failure writing the output (nothing half-written), 2 bad arguments.");
}

}  // namespace overcast::cli
