// `overcast play` end to end: a window room on a ground with a crate the glTF animates (it slides
// 1 m in 0.2 s, then rests), baked small, played along a look-at path. Checks what each frame did
// (stats.json and --json agree), that the crate is evaluated exactly on the frames it moved, the
// budgets, byte-identical frames on a second run, and the bad-input refusals (exit 2, nothing
// written).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "e2e_support.hpp"
#include <overcast/baker/scene.hpp>
#include "scene_builders.hpp"

namespace {

using namespace overcast;
namespace fs = std::filesystem;
using overcast::clitest::run_overcast;
using overcast::clitest::read_text;
using overcast::clitest::write_text;

class PlayCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("overcast_play_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    baker::Scene s;
    test::add_window_room(s, glm::vec3(0.6f));
    test::add_ground(s, 8.0f, glm::vec3(0.3f), -0.01f);
    const std::size_t crate_first = s.meshes.size();
    test::add_box(s, {3.0f, 0.0f, 3.0f}, {3.6f, 0.6f, 3.6f}, glm::vec3(0.7f), true);
    ASSERT_TRUE(baker::save_gltf(s, path("level.gltf")).ok());
    // The crate's 6 quads (one node each) slide +x by 1 m over 0.2 s: a second buffer holds the
    // keyframes, so the first stays as written.
    nlohmann::json doc = nlohmann::json::parse(read_text(path("level.gltf")));
    const float keys[] = {0.0f, 0.2f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f};
    std::vector<unsigned char> bytes(sizeof keys);
    std::memcpy(bytes.data(), keys, sizeof keys);
    const int b = static_cast<int>(doc["buffers"].size());
    doc["buffers"].push_back({{"byteLength", bytes.size()}, {"uri", "data:application/octet-stream;base64," + test::base64(bytes)}});
    const int v = static_cast<int>(doc["bufferViews"].size());
    doc["bufferViews"].push_back({{"buffer", b}, {"byteOffset", 0}, {"byteLength", 8}});
    doc["bufferViews"].push_back({{"buffer", b}, {"byteOffset", 8}, {"byteLength", 24}});
    const int a = static_cast<int>(doc["accessors"].size());
    doc["accessors"].push_back({{"bufferView", v}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"},
                                {"min", {0.0}}, {"max", {0.2}}});
    doc["accessors"].push_back({{"bufferView", v + 1}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}});
    nlohmann::json channels = nlohmann::json::array();
    for (std::size_t m = crate_first; m < crate_first + 6; ++m)
      channels.push_back({{"sampler", 0}, {"target", {{"node", m}, {"path", "translation"}}}});
    doc["animations"] = {{{"samplers", {{{"input", a}, {"output", a + 1}}}}, {"channels", channels}}};
    write_text(path("level.gltf"), doc.dump());
    const auto bake = run_overcast("bake " + path("level.gltf") + " -o " + path("level.ovc") +
                                   " --spacing 1 --rays 32 --occlusion-rays 32 --bounces 1");
    ASSERT_EQ(bake.exit_code, 0) << bake.err;
    // Six frames circling the room, looking at the crate's start.
    std::string csv = "x,y,z,tx,ty,tz\n";
    for (int i = 0; i < 6; ++i) csv += std::to_string(-6.0f + 2.0f * i) + ",2.5,7,3.3,0.3,3.3\n";
    write_text(path("path.csv"), csv);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string play(const std::string& out, const std::string& extra = "") const {
    return "play " + path("level.ovc") + " --scene " + path("level.gltf") + " -o " + path(out) + " --camera-path " +
           path("path.csv") + " --backend cpu --size 64x36 --fps 10 --radius 6" + extra;
  }
  fs::path dir_;
};

TEST_F(PlayCli, EachFrameStreamsMovesAndRenders) {
  const auto r = run_overcast(play("frames", " --json --budget 16MiB --gpu-budget 1MiB"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j, nlohmann::json::parse(read_text(path("frames/stats.json"))));
  EXPECT_EQ(j["frames"].get<int>(), 6);
  EXPECT_EQ(j["dynamic_objects"].get<int>(), 6);  // the crate's six quads
  const auto& frames = j["per_frame"];
  ASSERT_EQ(frames.size(), 6u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    EXPECT_TRUE(fs::exists(path("frames/" + f["image"].get<std::string>()))) << i;
    EXPECT_NEAR(f["time"].get<double>(), 0.1 * static_cast<double>(i), 1e-12);
    // Frames 0-2 place or move the crate (t = 0, 0.1, 0.2); from t = 0.2 on it rests.
    const int moved = i <= 2 ? 6 : 0;
    EXPECT_EQ(f["objects_moved"].get<int>(), moved) << i;
    EXPECT_EQ(f["atlas_evaluations"].get<int>(), moved) << i;  // an object that did not move costs nothing
    EXPECT_LE(f["gpu_pool_bytes"].get<std::uint64_t>(), 1024u * 1024u);
    EXPECT_LE(f["cpu_resident_bytes"].get<std::uint64_t>(), 16u << 20);
    EXPECT_GT(f["cells_resident"].get<int>(), 0);
  }
  EXPECT_GT(frames[0]["uploaded_bytes"].get<std::uint64_t>(), 0u);
  // Frame 0 gives the renderer the whole scene; later frames upload only what changed, and a
  // frame where nothing moved and no cell came or went uploads nothing.
  EXPECT_TRUE(frames[0]["scene_updated"].get<bool>());
  for (std::size_t i = 1; i < frames.size(); ++i) {
    EXPECT_FALSE(frames[i]["scene_updated"].get<bool>()) << i;
    const bool idle = frames[i]["objects_moved"].get<int>() == 0 && frames[i]["cells_loaded"].get<int>() == 0 &&
                      frames[i]["cells_evicted"].get<int>() == 0 && frames[i]["uploaded_bytes"].get<std::uint64_t>() == 0;
    if (idle) {
      EXPECT_EQ(frames[i]["device_uploaded_bytes"].get<std::uint64_t>(), 0u) << i;
    }
  }
  // The same inputs give the same frames, byte for byte.
  const auto again = run_overcast(play("again", " --budget 16MiB --gpu-budget 1MiB"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (int i = 0; i < 6; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", i);
    EXPECT_EQ(read_text(path(std::string("frames/") + name)), read_text(path(std::string("again/") + name))) << name;
  }
  EXPECT_NE(again.out.find("6 frames at 10 fps (cpu), 6 dynamic objects, 18 atlas evaluations"), std::string::npos)
      << again.out;

  // The MP4 beside the frames: every frame, H.264 at the frames' size (ffmpeg from tools/bootstrap.sh;
  // without it play says so and writes none).
  const bool have_ffmpeg = std::system("command -v ffmpeg > /dev/null 2>&1") == 0;
  const char* require = std::getenv("OVERCAST_REQUIRE_FFMPEG");
  if (require != nullptr && std::string(require) == "1") {
    ASSERT_TRUE(have_ffmpeg) << "OVERCAST_REQUIRE_FFMPEG=1 but ffmpeg is not on PATH (tools/bootstrap.sh installs it)";
  }
  if (have_ffmpeg) {
    EXPECT_EQ(j["video"], "play.mp4");
    ASSERT_TRUE(fs::exists(path("frames/play.mp4")));
    const std::string probe = path("probe.txt");
    ASSERT_EQ(std::system(("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                           "stream=codec_name,width,height,nb_read_frames -of csv=p=0 " +
                           path("frames/play.mp4") + " > " + probe)
                              .c_str()),
              0);
    EXPECT_EQ(read_text(probe), "h264,64,36,6\n");
    EXPECT_NE(again.out.find("video: " + path("again/play.mp4")), std::string::npos) << again.out;
    // No temporary file is left beside it.
    for (const auto& e : fs::directory_iterator(path("frames")))
      EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  } else {
    EXPECT_TRUE(j["video"].is_null());
    EXPECT_NE(again.out.find("video: none (no ffmpeg on PATH"), std::string::npos) << again.out;
  }
  // The stats as a chart beside them, and in the report's Fly-through section.
  const std::string svg = read_text(path("frames/stats.svg"));
  EXPECT_NE(svg.find("overcast play: " + path("level.ovc")), std::string::npos);
  EXPECT_NE(svg.find("data-label=\"GPU: atlas + probe slots + vertex records in use\""), std::string::npos);
  const auto report = run_overcast("report " + path("level.ovc") + " --scene " + path("level.gltf") + " -o " +
                                   path("report.html") + " --play " + path("frames/stats.json") +
                                   " --cameras 1 --paths 2 --size 64x36");
  ASSERT_EQ(report.exit_code, 0) << report.err;
  const std::string html = read_text(path("report.html"));
  EXPECT_NE(html.find("Fly-through"), std::string::npos);
  EXPECT_NE(html.find("data-label=\"atlas texels\""), std::string::npos);
  write_text(path("bad_stats.json"), "{\"per_frame\": [{\"cpu_resident_bytes\": \"lots\"}]}");
  const auto bad = run_overcast("report " + path("level.ovc") + " --scene " + path("level.gltf") + " -o " +
                                path("bad.html") + " --play " + path("bad_stats.json"));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find(path("bad_stats.json") + ": per_frame[0].cpu_resident_bytes must be a byte count"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(path("bad.html")));

  const auto none = run_overcast(play("nomp4", " --no-mp4"));
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_FALSE(fs::exists(path("nomp4/play.mp4")));
  EXPECT_NE(none.out.find("video: none (--no-mp4)"), std::string::npos) << none.out;
}

// The GPU bytes `audit` reports for a budget are the renderer's: the plan (atlas, probe pool,
// fixed bytes) is play's, the Vulkan backend allocates exactly `allocated_bytes` every frame, and
// the slots the pool fills along the same path are the audit's, frame by frame.
TEST_F(PlayCli, GpuBytesAreTheAuditsToTheByte) {
  std::string xyz;
  for (int i = 0; i < 6; ++i) xyz += std::to_string(-6.0f + 2.0f * i) + ",2.5," + std::to_string(7.0f - 2.0f * i) + "\n";
  write_text(path("xyz.csv"), xyz);
#if OVERCAST_HAVE_VULKAN
  const std::string backend = "vulkan";
  // Mesa's Vulkan driver leaks at unload (tools/test.sh runs the Vulkan tests without leak
  // detection for it): the same for this Vulkan run, ASan's other checks kept. The child inherits
  // the variable; it is put back after.
  const char* before = std::getenv("ASAN_OPTIONS");
  const std::string saved = before ? before : "";
  ::setenv("ASAN_OPTIONS", "detect_leaks=0:abort_on_error=1", 1);
#else
  const std::string backend = "cpu";
#endif
  // Staged (the layout the audit counts), and imported in place where the device can.
  const std::string common = " --scene " + path("level.gltf") + " --camera-path " + path("xyz.csv") + " --backend " + backend +
                             " --size 32x18 --fps 10 --radius 6 --gpu-budget 1MiB --slot-probes 32 --json";
  const auto p = run_overcast("play " + path("level.ovc") + " -o " + path("gpu") + common + " --no-host-import");
  const auto imported = run_overcast("play " + path("level.ovc") + " -o " + path("gpu_import") + common);
#if OVERCAST_HAVE_VULKAN
  if (before) {
    ::setenv("ASAN_OPTIONS", saved.c_str(), 1);
  } else {
    ::unsetenv("ASAN_OPTIONS");
  }
#endif
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const auto a = run_overcast("audit " + path("level.ovc") + " --budget ps4:gpu=1MiB --camera-path " + path("xyz.csv") +
                              " --radius 6 --atlas-blocks 6 --slot-probes 32 --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const nlohmann::json pj = p.json(), aj = a.json();
  const nlohmann::json& plan = pj["gpu"];
  const nlohmann::json& gpu = aj["gpu"];
  ASSERT_TRUE(gpu.is_object()) << aj.dump();
  for (const char* key : {"budget_bytes", "slot_probes", "slot_bytes", "atlas_bytes", "fixed_bytes", "pool_slots",
                          "pool_bytes", "luminance_fixed_bytes", "luminance_level_bytes", "luminance_pool_bytes",
                          "allocated_bytes"})
    EXPECT_EQ(plan[key], gpu[key]) << key;
  EXPECT_LE(gpu["allocated_bytes"].get<std::uint64_t>(), 1u << 20);
  EXPECT_EQ(gpu["slot_bytes"].get<std::uint64_t>(), 32u * (192 + 16));
  const std::uint64_t records_pool = gpu["luminance_pool_bytes"].get<std::uint64_t>();
  EXPECT_GT(records_pool, 0u);  // the level has vertex-lit meshes
  EXPECT_LE(records_pool, gpu["luminance_level_bytes"].get<std::uint64_t>());
  EXPECT_EQ(gpu["allocated_bytes"].get<std::uint64_t>(),
            gpu["pool_bytes"].get<std::uint64_t>() + gpu["atlas_bytes"].get<std::uint64_t>() + records_pool);
  const auto& frames = pj["per_frame"];
  const auto& used = gpu["used_bytes_per_frame"];
  ASSERT_EQ(frames.size(), 6u);
  ASSERT_EQ(used.size(), 6u);
  const std::uint64_t slot = gpu["slot_bytes"].get<std::uint64_t>(), atlas = gpu["atlas_bytes"].get<std::uint64_t>();
  std::uint64_t peak = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::uint64_t held = atlas + frames[i]["gpu_slots_used"].get<std::uint64_t>() * slot +
                               frames[i]["luminance_used_bytes"].get<std::uint64_t>();
    EXPECT_EQ(held, used[i].get<std::uint64_t>()) << "frame " << i;
    EXPECT_EQ(frames[i]["luminance_pool_bytes"].get<std::uint64_t>(), records_pool) << "frame " << i;
    EXPECT_GT(frames[i]["meshes_mirrored"].get<std::uint64_t>(), 0u) << "frame " << i;
    peak = std::max(peak, held);
#if OVERCAST_HAVE_VULKAN
    // What the Vulkan backend created for the probes, the atlas and the staged vertex records,
    // every frame (nothing grows).
    EXPECT_EQ(frames[i]["gpu_luminance_bytes"].get<std::uint64_t>(), records_pool) << "frame " << i;
    EXPECT_EQ(frames[i]["gpu_probe_bytes"].get<std::uint64_t>() + frames[i]["gpu_atlas_bytes"].get<std::uint64_t>() +
                  frames[i]["gpu_luminance_bytes"].get<std::uint64_t>(),
              gpu["allocated_bytes"].get<std::uint64_t>())
        << "frame " << i;
    // Atlas texels go up only for the objects the World evaluated again: the crate's six quads
    // while it slides (frames 1 and 2, 8 texels x 7 RGBA32F each), nothing once it rests.
    if (i > 0) {
      const std::uint64_t evaluated = frames[i]["atlas_evaluations"].get<std::uint64_t>();
      EXPECT_EQ(evaluated, i <= 2 ? 6u : 0u) << "frame " << i;
      EXPECT_EQ(frames[i]["atlas_upload_bytes"].get<std::uint64_t>(), evaluated * 8 * 16 * 7) << "frame " << i;
    }
#endif
  }
  EXPECT_EQ(peak, gpu["peak_used_bytes"].get<std::uint64_t>());
  EXPECT_GT(peak, atlas);  // the pool held cells

  // Where the device imports the mapping, the vertex records are read in place: no record pool
  // and no device bytes for them; the probes and the atlas are the plan's as above. The frames
  // are the staged run's, pixel for pixel (the CPU backend always goes through the pool).
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  const nlohmann::json ij = imported.json();
  ASSERT_EQ(ij["per_frame"].size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& f = ij["per_frame"][i];
#if OVERCAST_HAVE_VULKAN
    // No pool where it imports; where it cannot, the staged pool of the plan.
    const std::uint64_t pool = f["luminance_pool_bytes"].get<std::uint64_t>();
    EXPECT_TRUE(pool == 0 || pool == records_pool) << "frame " << i << ": " << pool;
    EXPECT_EQ(f["gpu_luminance_bytes"].get<std::uint64_t>(), pool) << "frame " << i;
    EXPECT_EQ(f["gpu_probe_bytes"].get<std::uint64_t>() + f["gpu_atlas_bytes"].get<std::uint64_t>() +
                  f["gpu_luminance_bytes"].get<std::uint64_t>(),
              gpu["allocated_bytes"].get<std::uint64_t>() - records_pool + f["luminance_pool_bytes"].get<std::uint64_t>())
        << "frame " << i;
#endif
    const std::string name = f["image"].get<std::string>();
    EXPECT_EQ(read_text(path("gpu_import/" + name)), read_text(path("gpu/" + name))) << name;
  }

  // Under the level's fixed GPU bytes: exit 2, both numbers, nothing written.
  const std::uint64_t fixed = gpu["fixed_bytes"].get<std::uint64_t>();
  const auto refused = run_overcast("audit " + path("level.ovc") + " --budget ps4:gpu=" + std::to_string(fixed - 1) +
                                    " --atlas-blocks 6 --slot-probes 32 --svg " + path("refused.svg"));
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("the GPU budget of " + std::to_string(fixed - 1) + " bytes is below the level's fixed GPU bytes, " +
                             std::to_string(fixed)),
            std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(path("refused.svg")));
  // A budget the wanted cells overflow: the pool is what fits, and the audit says over (exit 3).
  const std::uint64_t tight = fixed + slot;
  const auto over = run_overcast("audit " + path("level.ovc") + " --budget ps4:gpu=" + std::to_string(tight) +
                                 " --camera-path " + path("xyz.csv") + " --radius 6 --atlas-blocks 6 --slot-probes 32 --json");
  EXPECT_EQ(over.exit_code, 3) << over.err;
  EXPECT_NE(over.err.find("over budget: gpu"), std::string::npos) << over.err;
  const nlohmann::json oj = over.json();
  EXPECT_LE(oj["gpu"]["peak_used_bytes"].get<std::uint64_t>(), tight);
  EXPECT_GT(oj["gpu"]["peak_wanted_bytes"].get<std::uint64_t>(), tight);
  EXPECT_GT(oj["gpu"]["waiting_cell_frames"].get<std::uint64_t>(), 0u);
}

TEST_F(PlayCli, BadInputExitsTwoAndWritesNothing) {
  write_text(path("nan.csv"), "1,2,3\nnan,2,3\n");
  write_text(path("far.csv"), "1,2,3\n1e9,2,3\n");
  write_text(path("mixed.csv"), "1,2,3\n1,2,3,4,5,6\n");
  write_text(path("self.csv"), "1,2,3,1,2,3\n");
  struct Case {
    std::string args, message;
  };
  const std::string base = "play " + path("level.ovc") + " --scene " + path("level.gltf") + " -o " + path("out");
  const Case cases[] = {
      {base + " --camera-path " + path("nan.csv"), "nan.csv:2"},
      {base + " --camera-path " + path("far.csv"), "beyond 1e7 m"},
      {base + " --camera-path " + path("mixed.csv"), "mixed.csv:2"},
      {base + " --camera-path " + path("self.csv"), "the target is the eye"},
      {base + " --camera-path " + path("missing.csv"), "cannot read the camera path"},
      {base + " --camera-path " + path("path.csv") + " --fps 0", "--fps"},
      {base + " --camera-path " + path("path.csv") + " --frames 7", "more than the path's 6 rows"},
      {base + " --camera-path " + path("path.csv") + " --backend cpu --gpu-budget 100", "is below the level's fixed GPU bytes, 330256 (the object atlas for 6 objects, 10752 bytes"},
      {base + " --camera-path " + path("path.csv") + " --gpu-budget lots", "--gpu-budget"},
      {base, "give --camera-path or --camera"},
      {"play " + path("level.ovc") + " --scene " + path("nowhere.gltf") + " -o " + path("out") + " --camera-path " +
           path("path.csv") + " --backend cpu",
       "nowhere.gltf"},
  };
  for (const Case& c : cases) {
    const auto r = run_overcast(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(path("out"))) << c.args;
  }
}

}  // namespace
