// Sharded bakes in process (spec/shard.md): for any shard count (empty shards included) and the
// settings that change what is global (occlusion or none, vertex lighting or none, mesh lighting
// measured or forced, explicit probes, authoring sections), the N shards, each through its file
// bytes, merge in any order to exactly the container bytes of the single-run bake.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/shard.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include "scene_builders.hpp"

namespace {

using namespace overcast;

baker::Scene shard_scene() {
  baker::Scene s;
  test::add_window_room(s, glm::vec3(0.6f, 0.5f, 0.4f));
  test::add_ground(s, 30.0f, glm::vec3(0.3f), -0.05f);
  test::add_box(s, {6, 0, 0}, {7, 1, 1}, glm::vec3(0.5f), true);
  test::add_box(s, {-1, 0, 4}, {0, 2, 5}, glm::vec3(0.4f), true);
  return s;
}

std::vector<std::byte> file_bytes(const baker::BakeOutput& out) {
  auto sections = format::bake_sections(out.data);
  EXPECT_TRUE(sections.ok()) << (sections.ok() ? "" : sections.error().message);
  if (!sections.ok()) return {};
  auto bytes = format::write_container(*sections);
  EXPECT_TRUE(bytes.ok());
  return bytes.ok() ? *bytes : std::vector<std::byte>{};
}

struct Variant {
  std::string name;
  baker::BakeSettings settings;
};

std::vector<Variant> variants() {
  baker::BakeSettings base;
  base.bounds = std::make_pair(glm::vec3(-1.5f, 0.5f, -1), glm::vec3(7.5f, 2.5f, 5.5f));
  base.rays = 16;
  base.bounces = 1;
  base.occlusion_rays = 16;
  base.cell = 2.0f;
  base.threads = 2;
  std::vector<Variant> v;
  v.push_back({"grid, occlusion, mesh lighting auto, authoring", base});
  v.back().settings.keep_authoring = true;
  v.push_back({"explicit probes, no occlusion, mesh lighting probes", base});
  v.back().settings.probes = {{0.5f, 1, 0.5f}, {3, 1.5f, 2}, {6.5f, 2, 0.5f}, {-0.5f, 1, 4.5f}, {2, 0.2f, 2}, {5, 1, 4}};
  v.back().settings.occlusion_rays = 0;
  v.back().settings.mesh_lighting = baker::MeshLightingChoice::kProbes;
  v.push_back({"no vertex lighting", base});
  v.back().settings.vertex_lighting = baker::VertexLighting::kNone;
  v.push_back({"box occlusion (record version 2), authoring", base});
  v.back().settings.occlusion_model = codec::OcclusionModel::kBox;
  v.back().settings.keep_authoring = true;
  return v;
}

/// The scene with a point lamp in the room (lit by the sky and the lamp: light sources auto).
baker::Scene lamp_scene() {
  baker::Scene s = shard_scene();
  baker::PunctualLight l;
  l.type = baker::PunctualLight::Type::kPoint;
  l.name = "lamp";
  l.position = glm::vec3(1.5f, 1.8f, 1.5f);
  l.intensity = 5.0f;
  l.color = glm::vec3(1.0f, 0.9f, 0.7f);
  s.lights.push_back(l);
  return s;
}

TEST(BakerShard, MergedShardsAreTheSingleRunBakeForAnyShardCount) {
  const baker::Scene sky_only = shard_scene(), lamp = lamp_scene();
  const baker::Sky sky = baker::Sky::cie_overcast(2.0f);
  std::vector<Variant> all = variants();
  all.push_back({"a point lamp and the sky", all.front().settings});
  all.push_back({"no bounce cache", all.front().settings});
  all.back().settings.bounce_cache = false;
  for (const Variant& var : all) {
    SCOPED_TRACE(var.name);
    const baker::Scene& scene = var.name == "a point lamp and the sky" ? lamp : sky_only;
    auto single = baker::bake(scene, sky, var.settings);
    ASSERT_TRUE(single.ok()) << single.error().message;
    const std::vector<std::byte> reference = file_bytes(*single);
    ASSERT_FALSE(reference.empty());
    for (std::uint32_t n : {1u, 2u, 3u, 7u, 64u}) {
      SCOPED_TRACE("N = " + std::to_string(n));
      std::vector<baker::ShardData> shards;
      std::vector<std::string> names;
      std::size_t empty = 0;
      std::uint64_t rays = 0;
      for (std::uint32_t k = 0; k < n; ++k) {
        auto sd = baker::bake_shard(scene, sky, var.settings, k, n);
        ASSERT_TRUE(sd.ok()) << sd.error().message;
        empty += sd->probes.empty() && sd->meshes.empty() ? 1 : 0;
        rays += sd->rays_traced;
        // Through the file: what merge reads is what the shard wrote, and writes the same bytes back.
        auto bytes = baker::shard_file_bytes(*sd);
        ASSERT_TRUE(bytes.ok()) << bytes.error().message;
        auto back = baker::read_shard_memory(*bytes);
        ASSERT_TRUE(back.ok()) << back.error().message;
        auto again = baker::shard_file_bytes(*back);
        ASSERT_TRUE(again.ok());
        EXPECT_TRUE(*again == *bytes) << "shard " << k << " does not round-trip";
        shards.push_back(std::move(*back));
        names.push_back("shard" + std::to_string(k));
      }
      if (n <= 3) {
        EXPECT_EQ(empty, 0u) << "a shard got no work although there are more cells than shards";
      }
      if (n == 64) {
        EXPECT_GT(empty, 0u) << "64 shards of fewer work cells: some must be empty";
      }
      if (var.settings.bounce_cache) {
        // Each shard gathers the bounce cache's entries its own rays read (lighting.md 12.5):
        // the same entries, so the same bytes, gathered once per shard that reads them.
        EXPECT_GE(rays, single->report.rays_traced);
      } else {
        EXPECT_EQ(rays, single->report.rays_traced) << "the shards traced other rays than the single run";
      }
      std::reverse(shards.begin(), shards.end());
      std::reverse(names.begin(), names.end());
      auto ok = baker::check_shards(shards, names);
      ASSERT_TRUE(ok.ok()) << ok.error().message;
      auto merged = baker::merge_shards(shards);
      ASSERT_TRUE(merged.ok()) << merged.error().message;
      EXPECT_TRUE(file_bytes(*merged) == reference) << "the merged container differs from the single run";
      EXPECT_EQ(merged->data.occlusion_record_version, static_cast<std::uint32_t>(var.settings.occlusion_model));
      EXPECT_EQ(merged->report.moved_probes, single->report.moved_probes);
      EXPECT_EQ(merged->report.meshes_lit_by_probes, single->report.meshes_lit_by_probes);
      EXPECT_EQ(merged->report.light_sources, single->report.light_sources);
      EXPECT_EQ(merged->report.punctual_lights, single->report.punctual_lights);
    }
  }
}

TEST(BakerShard, ShardsAreBalancedByRaysNotByProbes) {
  // A dense cluster of meshes in one corner: by probe count the shards would be even, by rays the
  // shard holding the meshes gets fewer probes.
  baker::Scene scene;
  test::add_ground(scene, 6.0f, glm::vec3(0.3f));
  for (int i = 0; i < 6; ++i) {
    const float x = -5.0f + 0.3f * static_cast<float>(i);
    test::add_box(scene, {x, 0, -5}, {x + 0.2f, 0.5f, -4.8f}, glm::vec3(0.5f), true);
  }
  const baker::Sky sky = baker::Sky::uniform(glm::vec3(1.0f));
  baker::BakeSettings s = test::quick_bake(8, 0, 8);
  s.probe_rays_max = 8;
  s.cell = 2.0f;
  std::vector<std::uint64_t> nominal;
  std::vector<std::size_t> probes, meshes;
  for (std::uint32_t k = 0; k < 2; ++k) {
    auto sd = baker::bake_shard(scene, sky, s, k, 2);
    ASSERT_TRUE(sd.ok()) << sd.error().message;
    std::uint64_t cost = sd->probes.size() * (8 + 8);
    for (const auto& m : sd->meshes) cost += (m.vertices.size() + m.tests.size()) * (32 + 8);
    nominal.push_back(cost);
    probes.push_back(sd->probes.size());
    meshes.push_back(sd->meshes.size());
  }
  // Each shard's nominal rays are within one work cell's worth of half the total.
  const double total = static_cast<double>(nominal[0] + nominal[1]);
  for (std::uint64_t c : nominal) EXPECT_NEAR(static_cast<double>(c) / total, 0.5, 0.2);
  // The boxes are at the lowest z: the first shard has them, and so fewer probes.
  ASSERT_GT(meshes[0], meshes[1]);
  EXPECT_LT(probes[0] * 3, probes[1] * 2) << "the split followed the probe count, not the rays";
}

TEST(BakerShard, CheckShardsFindsItemsClaimedTwiceOrByNoFile) {
  const baker::Scene scene = shard_scene();
  const baker::Sky sky = baker::Sky::cie_overcast(2.0f);
  baker::BakeSettings s = variants().front().settings;
  std::vector<baker::ShardData> shards;
  const std::vector<std::string> names = {"a.ovcs", "b.ovcs", "c.ovcs"};
  for (std::uint32_t k = 0; k < 3; ++k) {
    auto sd = baker::bake_shard(scene, sky, s, k, 3);
    ASSERT_TRUE(sd.ok()) << sd.error().message;
    ASSERT_FALSE(sd->probes.empty());
    shards.push_back(std::move(*sd));
  }
  ASSERT_TRUE(baker::check_shards(shards, names).ok());
  {  // a probe of b also in c (same K ranges, forged content)
    auto forged = shards;
    forged[2].probes.push_back(forged[1].probes.front());
    auto r = baker::check_shards(forged, names);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("overlap: probe " + std::to_string(shards[1].probes.front().index) +
                                     " is in b.ovcs and c.ovcs"),
              std::string::npos)
        << r.error().message;
  }
  {  // a probe of b in no file
    auto forged = shards;
    forged[1].probes.erase(forged[1].probes.begin());
    auto r = baker::check_shards(forged, names);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("gap: probe " + std::to_string(shards[1].probes.front().index) + " is in no shard file"),
              std::string::npos)
        << r.error().message;
  }
  {  // headers claiming four billion probes: refused without allocating by the claim
    auto forged = shards;
    for (auto& sd : forged) sd.probe_count = 4'000'000'000u;
    auto r = baker::check_shards(forged, names);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("gap: probe"), std::string::npos) << r.error().message;
  }
  {  // a mesh in two files
    auto forged = shards;
    std::size_t with = 0;
    while (with < forged.size() && forged[with].meshes.empty()) ++with;
    ASSERT_LT(with, forged.size());
    forged[(with + 1) % 3].meshes.push_back(forged[with].meshes.front());
    auto r = baker::check_shards(forged, names);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("overlap: mesh"), std::string::npos) << r.error().message;
  }
}

}  // namespace
