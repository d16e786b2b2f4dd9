// The runtime over real containers (format::bake_sections + codec encoders): zero-copy views,
// nearest probes across resident cells vs brute force, weight invariants, the orientation term,
// occlusion in a sealed box (dark inside with occlusion, leaking without), atlas objects, bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/runtime/surroundings.hpp>
#include <overcast/runtime/world.hpp>
#include "sections.hpp"

namespace rt = overcast::runtime;
namespace oc = overcast::codec;
namespace fmt = overcast::format;

namespace {
constexpr float kPi = 3.14159265358979f;

struct SynthProbe {
  glm::vec3 p{};
  oc::Sh3Rgb sh{};
  bool valid = true;
  oc::OcclusionRecord occ{};
};

oc::Sh3Rgb sky(float L) {
  oc::Sh3Rgb f{};
  f.c[0] = glm::vec3(L * std::sqrt(4.0f * kPi));
  return f;
}

// Sorts probes into 16 m (or cell_size) streaming cells and builds every section.
std::vector<std::byte> make_container(std::vector<SynthProbe> probes, float cell_size, float max_dist,
                                      bool with_occlusion, bool compress = false) {
  auto cell_of = [&](glm::vec3 p) {
    return std::array<int, 3>{int(std::floor(p.x / cell_size)), int(std::floor(p.y / cell_size)),
                              int(std::floor(p.z / cell_size))};
  };
  std::stable_sort(probes.begin(), probes.end(), [&](const SynthProbe& a, const SynthProbe& b) {
    return cell_of(a.p) < cell_of(b.p);
  });
  fmt::BakeData d;
  d.layout.kind = static_cast<std::uint32_t>(fmt::ProbeLayoutKind::kExplicit);
  d.layout.probe_count = static_cast<std::uint32_t>(probes.size());
  d.layout.occlusion_max_distance = max_dist;
  d.streaming.cell_size = cell_size;
  for (std::size_t i = 0; i < probes.size(); ++i) {
    fmt::ProbePosition pp;
    pp.position[0] = probes[i].p.x;
    pp.position[1] = probes[i].p.y;
    pp.position[2] = probes[i].p.z;
    pp.flags = probes[i].valid ? fmt::kProbeValid : 0u;
    d.probes.push_back(pp);
    d.probe_sh.push_back(oc::encode_probe_sh(probes[i].sh));
    if (with_occlusion) d.occlusion.push_back(probes[i].occ);
    const auto c = cell_of(probes[i].p);
    if (d.cells.empty() || std::memcmp(d.cells.back().coord, c.data(), sizeof c) != 0) {
      fmt::StreamingCell sc;
      std::memcpy(sc.coord, c.data(), sizeof c);
      sc.first_probe = static_cast<std::uint32_t>(i);
      for (int a = 0; a < 3; ++a) sc.bounds_min[a] = sc.bounds_max[a] = probes[i].p[a];
      d.cells.push_back(sc);
    }
    auto& sc = d.cells.back();
    ++sc.probe_count;
    for (int a = 0; a < 3; ++a) {
      sc.bounds_min[a] = std::min(sc.bounds_min[a], probes[i].p[a]);
      sc.bounds_max[a] = std::max(sc.bounds_max[a], probes[i].p[a]);
    }
  }
  d.streaming.cell_count = static_cast<std::uint32_t>(d.cells.size());
  fmt::BakeWriteOptions wo;
  wo.compress_records = compress;
  wo.container.zstd_level = 3;
  auto sections = fmt::bake_sections(d, wo);
  EXPECT_TRUE(sections.ok()) << (sections.ok() ? "" : fmt::to_string(sections.error()));
  auto bytes = fmt::write_container(*sections, wo.container);
  EXPECT_TRUE(bytes.ok());
  return bytes.ok() ? *bytes : std::vector<std::byte>{};
}

// Closest hit of a ray from o along unit d with the surface of the box [lo, hi]; max_dist if none.
float ray_box(glm::vec3 o, glm::vec3 d, glm::vec3 lo, glm::vec3 hi, float max_dist) {
  float t0 = -1e30f, t1 = 1e30f;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12f) {
      if (o[a] < lo[a] || o[a] > hi[a]) return max_dist;
      continue;
    }
    float ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1 || t1 <= 0) return max_dist;
  const float t = t0 > 0 ? t0 : t1;
  return std::min(t, max_dist);
}

// Occlusion record for a probe: analytic closest hits of 256 Fibonacci rays against the box walls,
// fitted and packed by the codec, as the baker does.
oc::OcclusionRecord occlusion_for(glm::vec3 p, glm::vec3 lo, glm::vec3 hi, float max_dist) {
  std::vector<glm::vec3> dirs;
  std::vector<float> dist;
  for (std::uint32_t i = 0; i < 256; ++i) {
    const float z = 1.0f - (2.0f * i + 1.0f) / 256.0f, r = std::sqrt(1.0f - z * z);
    const float phi = 2.0f * kPi * std::fmod(i * 0.6180339887f, 1.0f);
    const glm::vec3 d(r * std::cos(phi), r * std::sin(phi), z);
    dirs.push_back(d);
    dist.push_back(ray_box(p, d, lo, hi, max_dist));
  }
  return oc::encode_occlusion(oc::fit_occlusion(dirs, dist, max_dist), max_dist);
}

// The sealed box [-4,4] x [0,4] x [-4,4]: dark inside, uniform sky of radiance 1 outside; a 1 m
// probe grid on half-integer coordinates so probes sit 0.5 m either side of every wall.
const glm::vec3 kBoxLo(-4, 0, -4), kBoxHi(4, 4, 4);
std::vector<std::byte> sealed_box(bool with_occlusion) {
  std::vector<SynthProbe> probes;
  const float max_dist = 8.0f;
  for (int ix = 0; ix < 16; ++ix)  // x, z in -7.5 .. 7.5 and y in -1.5 .. 5.5, unit steps
    for (int iy = 0; iy < 8; ++iy)
      for (int iz = 0; iz < 16; ++iz) {
        const float x = -7.5f + static_cast<float>(ix), y = -1.5f + static_cast<float>(iy), z = -7.5f + static_cast<float>(iz);
        SynthProbe s;
        s.p = {x, y, z};
        const bool inside = x > kBoxLo.x && x < kBoxHi.x && y > kBoxLo.y && y < kBoxHi.y && z > kBoxLo.z && z < kBoxHi.z;
        s.sh = inside ? oc::Sh3Rgb{} : sky(1.0f);
        s.occ = occlusion_for(s.p, kBoxLo, kBoxHi, max_dist);
        probes.push_back(s);
      }
  return make_container(probes, 8.0f, max_dist, with_occlusion);
}

std::unique_ptr<rt::World> open_all(const std::vector<std::byte>& bytes, rt::WorldOptions o = {}) {
  o.worker_thread = false;
  auto w = rt::World::from_memory(bytes, o);
  EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message);
  if (!w.ok()) return nullptr;
  (*w)->update_all();
  (*w)->wait_idle();
  return std::move(*w);
}
}  // namespace

TEST(World, UncompressedSectionsAreUsedInPlaceAndZstdOnesDecodedIntoTheBudget) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 40.0f);
  std::vector<SynthProbe> probes(500);
  for (auto& p : probes) p = {{u(rng), u(rng) * 0.2f, u(rng)}, sky(0.5f), true, {}};
  const auto plain = make_container(probes, 16.0f, 4.0f, false, false);
  auto w = open_all(plain);
  ASSERT_TRUE(w);
  const auto pos = w->probes().positions;
  EXPECT_GE(reinterpret_cast<const std::byte*>(pos.data()), plain.data());
  EXPECT_LE(reinterpret_cast<const std::byte*>(pos.data() + pos.size()), plain.data() + plain.size());
  EXPECT_GT(w->cell_count(), 4u);
  // Fixed: the atlas, the mapped layout header and streaming index header (32 B) every query
  // reads (spec/container.md 5.1), and the lookup by coordinates: 16 B per row of cells with the
  // same (z, y) (the cells are in (z, y, x) order); the residency says the same, by part.
  // Cells out of that order (this fixture writes x slowest) add a 4-byte sorted position each.
  std::set<std::pair<std::int32_t, std::int32_t>> rows;
  bool sorted = true;
  std::uint64_t cells = 0;
  {
    auto c = fmt::Container::from_memory(plain);
    ASSERT_TRUE(c.ok());
    auto v = fmt::view_lighting(*c);
    ASSERT_TRUE(v.ok());
    for (std::size_t i = 0; i < v->cells.size(); ++i) {
      const auto& a = v->cells[i];
      rows.insert({a.coord[2], a.coord[1]});
      if (i > 0) {
        const auto& b = v->cells[i - 1];
        sorted = sorted && std::make_tuple(b.coord[2], b.coord[1], b.coord[0]) < std::make_tuple(a.coord[2], a.coord[1], a.coord[0]);
      }
    }
    cells = v->cells.size();
  }
  const std::uint64_t index_bytes = 32 + 16 * rows.size() + (sorted ? 0 : 4 * cells);
  EXPECT_EQ(w->streaming().stats().fixed_bytes, rt::VolumeAtlas::bytes_for(256) + 64 + index_bytes);
  const rt::Residency& res = w->residency();
  EXPECT_EQ(rt::Residency::total(res.fixed), w->streaming().stats().fixed_bytes);
  EXPECT_EQ(res.fixed[rt::Residency::kAtlas], rt::VolumeAtlas::bytes_for(256));
  EXPECT_EQ(res.fixed[rt::Residency::kOther], index_bytes);
  // Each cell: its probes' kd-tree, positions and SH (no occlusion section here) and its
  // 72-byte streaming index entry, in place.
  std::uint64_t probes_seen = 0;
  for (std::uint32_t c = 0; c < w->cell_count(); ++c) {
    const auto rc = w->cell_residency(c);
    EXPECT_EQ(rt::Residency::total(rc.bytes), w->streaming().footprint(c).bytes) << c;
    EXPECT_EQ(rc.bytes[rt::Residency::kOther], 72u) << c;
    const std::uint64_t n = (rc.bytes[rt::Residency::kProbes] - 0) / (16 + 24 + rt::ProbeIndex::bytes_for(1));
    EXPECT_EQ(rc.bytes[rt::Residency::kProbes], n * (16 + 24) + rt::ProbeIndex::bytes_for(n)) << c;
    EXPECT_EQ(rc.bytes[rt::Residency::kOcclusion], 0u);
    probes_seen += n;
  }
  EXPECT_EQ(probes_seen, 500u);

  const auto packed = make_container(probes, 16.0f, 4.0f, false, true);
  auto wz = open_all(packed);
  ASSERT_TRUE(wz);
  const auto posz = wz->probes().positions;
  const bool inside = reinterpret_cast<const std::byte*>(posz.data()) >= packed.data() &&
                      reinterpret_cast<const std::byte*>(posz.data()) < packed.data() + packed.size();
  EXPECT_FALSE(inside);  // decoded into pool memory
  EXPECT_GE(wz->streaming().stats().fixed_bytes, rt::VolumeAtlas::bytes_for(256) + 64 + std::uint64_t{500} * (16 + 24));
  // Same answers either way.
  for (int i = 0; i < 50; ++i) {
    const glm::vec3 p(u(rng), 2.0f, u(rng));
    auto a = w->irradiance(p, {0, 1, 0});
    auto b = wz->irradiance(p, {0, 1, 0});
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->x, b->x);
  }
  // A budget that cannot hold the decoded sections fails typed, it does not overshoot.
  rt::WorldOptions small;
  small.budget_bytes = rt::VolumeAtlas::bytes_for(256) + 1000;
  auto over = rt::World::from_memory(packed, small);
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.error().code, rt::Errc::kOverBudget);
}

TEST(World, NearestProbesAcrossResidentCellsMatchBruteForce) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 64.0f);
  std::vector<SynthProbe> probes(3000);
  for (std::size_t i = 0; i < probes.size(); ++i) {
    probes[i] = {{u(rng), u(rng) * 0.25f, u(rng)}, sky(1.0f), (i % 9) != 0, {}};
  }
  const auto bytes = make_container(probes, 16.0f, 4.0f, false);
  rt::WorldOptions o;
  o.worker_thread = true;
  auto wr = rt::World::from_memory(bytes, o);
  ASSERT_TRUE(wr.ok());
  rt::World& w = **wr;
  const auto pos = w.probes().positions;
  for (int round = 0; round < 3; ++round) {
    const glm::vec3 cam(u(rng), 0.0f, u(rng));
    w.update(cam, round == 2 ? 1000.0f : 20.0f);
    w.wait_idle();
    // Brute force over the valid probes whose streaming cell (floor(p / 16)) is resident.
    const auto resident = w.streaming().resident_cells();
    ASSERT_FALSE(resident.empty());
    for (int q = 0; q < 200; ++q) {
      const glm::vec3 p(u(rng), u(rng) * 0.25f, u(rng));
      rt::NeighborList got;
      w.nearest_probes(p, got);
      std::vector<std::pair<float, std::uint32_t>> all;
      for (std::uint32_t i = 0; i < pos.size(); ++i) {
        if (!(pos[i].flags & fmt::kProbeValid)) continue;
        const glm::vec3 pp(pos[i].position[0], pos[i].position[1], pos[i].position[2]);
        const glm::vec3 cp = glm::floor(pp / 16.0f);
        bool res = false;
        for (auto c : resident) {
          const auto f = w.streaming().footprint(c);
          const glm::vec3 cc = glm::floor(((f.bounds_min + f.bounds_max) * 0.5f) / 16.0f);
          if (cc == cp) res = true;
        }
        if (!res) continue;
        const glm::vec3 dd = pp - p;
        all.push_back({glm::dot(dd, dd), i});
      }
      std::sort(all.begin(), all.end());
      ASSERT_EQ(got.size(), std::min<std::size_t>(all.size(), rt::kProbeQueryCount));
      for (std::size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got.items()[k].probe, all[k].second) << "round " << round << " query " << q << " rank " << k;
      }
    }
  }
  w.update({-1e6f, 0, -1e6f}, 1.0f);  // nothing wanted: everything evicted
  w.wait_idle();
  auto none = w.sample({10, 1, 10}, {0, 1, 0});
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, rt::Errc::kNotResident);
}

TEST(World, WeightsAreNonNegativeAndSumToOne) {
  const auto bytes = sealed_box(true);
  auto w = open_all(bytes);
  ASSERT_TRUE(w);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-8.0f, 8.0f);
  int fallbacks = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::vec3 p(u(rng), u(rng) * 0.4f + 2.0f, u(rng));
    glm::vec3 n(u(rng), u(rng), u(rng));
    n = glm::length(n) > 0 ? glm::normalize(n) : glm::vec3(0, 1, 0);
    for (bool occ : {true, false}) {
      auto s = w->sample(p, n, {occ});
      ASSERT_TRUE(s.ok());
      const auto& wt = s->weights;
      ASSERT_GE(wt.count, 1u);
      ASSERT_LE(wt.count, rt::kProbeNeighbors);
      double sum = 0;
      for (std::size_t k = 0; k < wt.count; ++k) {
        EXPECT_GE(wt.items[k].weight, 0.0f);
        sum += wt.items[k].weight;
      }
      EXPECT_NEAR(sum, 1.0, 1e-5);
      fallbacks += wt.fallback;
    }
  }
  EXPECT_LT(fallbacks, 2000 / 10);
}

TEST(World, AllOccludedFallsBackToTheNearestProbe) {
  // Every probe sees a wall 1 cm away in every direction: any sample further is occluded.
  std::vector<SynthProbe> probes;
  for (int i = 0; i < 30; ++i) {
    SynthProbe s;
    const int row = i / 5;  // integer division: the grid row
    s.p = {float(i % 5), 1.0f, float(row)};
    s.sh = sky(float(i + 1));
    s.occ = occlusion_for(s.p, s.p - glm::vec3(0.01f), s.p + glm::vec3(0.01f), 4.0f);
    probes.push_back(s);
  }
  const auto bytes = make_container(probes, 16.0f, 4.0f, true);
  auto w = open_all(bytes);
  ASSERT_TRUE(w);
  const glm::vec3 p(2.3f, 1.2f, 3.4f);
  auto s = w->sample(p, {0, 1, 0});
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->weights.fallback);
  ASSERT_EQ(s->weights.count, 1u);
  EXPECT_EQ(s->weights.items[0].weight, 1.0f);
  rt::NeighborList near;
  w->nearest_probes(p, near);
  EXPECT_EQ(s->weights.items[0].probe, near.items()[0].probe);
  auto off = w->sample(p, {0, 1, 0}, {false});
  ASSERT_TRUE(off.ok());
  EXPECT_FALSE(off->weights.fallback);
  EXPECT_EQ(off->weights.count, rt::kProbeNeighbors);
}

// The talk: small objects must not get the same probes at all 8 corners. With the orientation
// term the weighted probe direction leans toward each corner's outward direction.
TEST(World, OrientationWeightsFavourProbesOnTheCornersSide) {
  std::vector<SynthProbe> probes;
  for (int x = -3; x <= 3; ++x)
    for (int y = -3; y <= 3; ++y)
      for (int z = -3; z <= 3; ++z) probes.push_back({{float(x), float(y), float(z)}, sky(1.0f), true, {}});
  const auto bytes = make_container(probes, 16.0f, 4.0f, false);
  auto w = open_all(bytes);
  ASSERT_TRUE(w);
  rt::Obb box;
  box.center = {0.5f, 0.5f, 0.5f};
  box.half_extents = glm::vec3(0.1f);
  const auto pos = w->probes().positions;
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 c = rt::obb_corner(box, k);
    const glm::vec3 out = glm::normalize(c - box.center);
    auto with = w->sample(c, out);
    auto without = w->sample(c, glm::vec3(0.0f));
    ASSERT_TRUE(with.ok() && without.ok());
    auto lean = [&](const rt::ProbeWeights& wt) {
      glm::vec3 m(0.0f);
      for (std::size_t i = 0; i < wt.count; ++i) {
        const auto& pp = pos[wt.items[i].probe].position;
        m += wt.items[i].weight * (glm::vec3(pp[0], pp[1], pp[2]) - c);
      }
      return glm::dot(m, out);
    };
    EXPECT_GT(lean(with->weights), lean(without->weights) + 0.05f) << "corner " << k;
  }
}

// The visible group (spec/lighting.md 11) on the same box, 10 cm inside its walls (zero-thickness
// walls, probes 0.5 m either side, so each point has about as many probes outside as inside):
// the plain blend's outside probes look only ~20% farther than the wall, inside the record's
// tolerance; they are not linked with the inside ones and see the point beyond the wall, so
// World::irradiance keeps the inside group. Facing the wall (towards the bright side).
TEST(World, VisibleGroupKeepsPointsBesideAWallOnTheirSide) {
  const auto bytes = sealed_box(true);
  auto w = open_all(bytes);
  ASSERT_TRUE(w);
  rt::WeightOptions plain;
  plain.visible_group = false;
  double mean_group = 0, mean_plain = 0, max_group = 0;
  int n = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (float side : {-1.0f, 1.0f}) {
      for (int step = 0; step < 12; ++step) {
        const float a = -2.75f + 0.5f * static_cast<float>(step);
        glm::vec3 p(a, 2.0f, -a);
        p[axis] = side > 0 ? kBoxHi[axis] - 0.1f : kBoxLo[axis] + 0.1f;
        glm::vec3 nrm(0.0f);
        nrm[axis] = side;
        auto g = w->irradiance(p, nrm);
        auto b = w->irradiance(p, nrm, plain);
        ASSERT_TRUE(g.ok() && b.ok());
        mean_group += g->y;
        mean_plain += b->y;
        max_group = std::max(max_group, double(g->y));
        ++n;
      }
    }
  }
  mean_group /= n;
  mean_plain /= n;
  std::printf("sealed box, 10 cm inside a wall, facing it: E mean %.4f with the visible group (max %.4f), %.4f with "
              "the plain blend; open outside E = pi\n", mean_group, max_group, mean_plain);
  EXPECT_GT(mean_plain, 0.05 * kPi) << "the plain blend must leak here, or the test shows nothing";
  EXPECT_LT(mean_group, 0.01 * kPi);
  EXPECT_LT(max_group, 0.05 * kPi);
}

TEST(World, SealedBoxStaysDarkInsideWithOcclusionAndLeaksWithout) {
  const auto bytes = sealed_box(true);
  auto w = open_all(bytes);
  ASSERT_TRUE(w);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-3.8f, 3.8f), uy(0.2f, 3.8f);
  double max_occ = 0, mean_occ = 0, mean_leak = 0;
  std::vector<double> occ_values;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    // Inside points near a wall, facing it (towards the bright probes behind it).
    glm::vec3 p(u(rng), uy(rng), u(rng));
    const int axis = i % 3 == 1 ? 1 : (i % 3 == 0 ? 0 : 2);
    const float side = (i / 3) % 2 ? 1.0f : -1.0f;
    p[axis] = side > 0 ? kBoxHi[axis] - 0.3f : kBoxLo[axis] + 0.3f;
    glm::vec3 nrm(0.0f);
    nrm[axis] = side;
    auto a = w->irradiance(p, nrm, {true});
    auto b = w->irradiance(p, nrm, {false});
    ASSERT_TRUE(a.ok() && b.ok());
    max_occ = std::max(max_occ, double(a->y));
    occ_values.push_back(a->y);
    mean_occ += a->y / n;
    mean_leak += b->y / n;
  }
  RecordProperty("inside_mean_with_occlusion", std::to_string(mean_occ));
  RecordProperty("inside_mean_without_occlusion", std::to_string(mean_leak));
  std::sort(occ_values.begin(), occ_values.end());
  const double p90 = occ_values[occ_values.size() * 9 / 10];
  std::printf("sealed box, inside 0.3 m from a wall, facing it: E mean %.4f (p90 %.4f, max %.4f) with "
              "occlusion, mean %.4f without; open outside E = pi\n", mean_occ, p90, max_occ, mean_leak);
  // The 8-byte cube is coarse along diagonals near edges and corners of the box (the worst points
  // sit 0.3 m from two walls), so the bound is on the mean and the 90th percentile.
  EXPECT_LT(mean_occ, 0.05 * kPi);
  EXPECT_LT(p90, 0.1 * kPi);
  EXPECT_GT(mean_leak, 0.3 * kPi);
  EXPECT_GT(mean_leak, 8.0 * mean_occ);
  // Outside, away from the box, an open up-facing point sees the sky: E = pi L.
  for (glm::vec3 p : {glm::vec3(-6.7f, 2.0f, -6.9f), glm::vec3(6.6f, 1.0f, 0.3f), glm::vec3(0.2f, 5.2f, 6.8f)}) {
    auto e = w->irradiance(p, {0, 1, 0});
    ASSERT_TRUE(e.ok());
    EXPECT_NEAR(e->x, kPi, 0.01f * kPi);
  }
}

TEST(World, ObjectsAreEvaluatedOnlyWhenTheyMove) {
  const auto bytes = sealed_box(true);
  auto w = open_all(bytes);
  ASSERT_TRUE(w);
  std::vector<rt::ObjectId> ids;
  for (int i = 0; i < 6; ++i) {
    rt::Obb b;
    b.center = {-6.0f + 2.0f * i, 2.0f, 6.0f};
    b.half_extents = {0.3f, 0.5f, 0.2f};
    auto id = w->add_object(b);
    ASSERT_TRUE(id.ok());
    ids.push_back(*id);
  }
  EXPECT_EQ(w->update_objects(), 6u);
  EXPECT_EQ(w->update_objects(), 0u);
  rt::Obb moved = *w->atlas().box(ids[1]);
  moved.center.x += 0.5f;
  ASSERT_TRUE(w->set_object_box(ids[1], moved).ok());
  EXPECT_EQ(w->update_objects(), 1u);
  EXPECT_EQ(w->atlas().stats().evaluations, 7u);
  // The atlas at a corner is the World's sample at that corner with the outward orientation,
  // tested from the box centre, less the object's shadow on its surroundings.
  rt::WeightOptions from_centre;
  from_centre.visibility_from = moved.center;
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 c = rt::obb_corner(moved, k);
    auto a = w->atlas().sample(ids[1], c);
    auto s = w->sample(c, glm::normalize(c - moved.center), from_centre);
    ASSERT_TRUE(a.ok() && s.ok());
    rt::NeighborList near;
    w->nearest_probes(c, near);
    const oc::Sh3Rgb want =
        rt::shadow_surroundings(w->probes(), near.items(), s->weights, w->static_normal_bias(), moved, c, s->radiance);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(a->c[i].x, want.c[i].x, 1e-5f);
  }
  // Without the shadow, the plain sample.
  moved.center.x -= 0.25f;
  ASSERT_TRUE(w->set_object_box(ids[1], moved).ok());
  EXPECT_EQ(w->update_objects({}, /*object_shadow=*/false), 1u);
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 c = rt::obb_corner(moved, k);
    auto a = w->atlas().sample(ids[1], c);
    auto s = w->sample(c, glm::normalize(c - moved.center), from_centre);
    ASSERT_TRUE(a.ok() && s.ok());
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(a->c[i].x, s->radiance.c[i].x, 1e-5f);
  }
  ASSERT_TRUE(w->remove_object(ids[0]).ok());
  auto again = w->add_object(moved);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(w->atlas().stats().blocks_in_use, 6u);
}

TEST(World, BadInputIsATypedErrorNotACrash) {
  std::vector<std::byte> junk(10000, std::byte{0x5a});
  auto a = rt::World::from_memory(junk);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().code, rt::Errc::kBadContainer);
  auto missing = rt::World::open("/nonexistent/dir/file.ovc");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/dir/file.ovc"), std::string::npos);
  // Every truncation of a real file fails cleanly or opens; never crashes.
  std::vector<SynthProbe> probes;
  probes.reserve(40);
  for (int i = 0; i < 40; ++i) probes.push_back({{float(i), 0, 0}, sky(1.0f), true, {}});
  const auto bytes = make_container(probes, 16.0f, 4.0f, false);
  for (std::size_t cut = 0; cut < bytes.size(); cut += 509) {
    std::vector<std::byte> t(bytes.begin(), bytes.begin() + cut);
    auto r = rt::World::from_memory(t);
    EXPECT_FALSE(r.ok());
  }
  rt::WorldOptions tiny;
  tiny.budget_bytes = 100;
  auto small = rt::World::from_memory(bytes, tiny);
  ASSERT_FALSE(small.ok());
  EXPECT_EQ(small.error().code, rt::Errc::kOverBudget);
}

namespace {
// The sections of a small valid bake: a 2x2x1 probe grid (1 m spacing) in one streaming cell,
// with occlusion, and one mesh of 4 vertices. Tests break one field each (the writer writes what
// it is given), so only that field stands between the file and validate.
std::vector<fmt::SectionInput> grid_sections() {
  fmt::BakeData d;
  d.metadata_json = R"({"fixture":"grid_sections"})";
  d.layout.kind = static_cast<std::uint32_t>(fmt::ProbeLayoutKind::kGrid);
  d.layout.dims[0] = 2;
  d.layout.dims[1] = 2;
  d.layout.dims[2] = 1;
  d.layout.occlusion_max_distance = 4.0f;
  fmt::StreamingCell cell;
  for (int i = 0; i < 4; ++i) {
    fmt::ProbePosition p;
    const int row = i / 2;  // integer division: the grid row
    p.position[0] = float(i % 2);
    p.position[1] = float(row);
    p.position[2] = 0.0f;
    d.probes.push_back(p);
    d.probe_sh.push_back(oc::encode_probe_sh(sky(1.0f)));
    d.occlusion.push_back(oc::OcclusionRecord{0x0123456789abcdefull});
  }
  cell.probe_count = 4;
  cell.bounds_max[0] = cell.bounds_max[1] = 1.0f;
  fmt::MeshEntry m;
  m.vertex_count = 4;
  d.meshes.push_back(m);
  for (int v = 0; v < 4; ++v) d.vertices.push_back({0x3c003c00u});
  cell.mesh_count = 1;
  cell.vertex_count = 4;
  d.cells.push_back(cell);
  d.streaming.cell_size = 4.0f;
  auto s = fmt::bake_sections(d);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : fmt::to_string(s.error()));
  return s.ok() ? *s : std::vector<fmt::SectionInput>{};
}

using overcast::test::section_of;

template <class T>
void patch(fmt::SectionInput& s, std::size_t at, T v) {
  ASSERT_LE(at + sizeof v, s.data.size());
  std::memcpy(s.data.data() + at, &v, sizeof v);
}

std::vector<std::byte> bytes_of(const std::vector<fmt::SectionInput>& sections) {
  auto b = fmt::write_container(sections);
  EXPECT_TRUE(b.ok());
  return b.ok() ? *b : std::vector<std::byte>{};
}

struct BrokenFile {
  std::string what;     ///< the broken field
  std::string message;  ///< a piece of the runtime's message naming the problem
  std::vector<std::byte> bytes;
};

// Containers validate rejects that the runtime used to open (issue 12).
std::vector<BrokenFile> broken_files() {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<BrokenFile> out;
  auto with = [&](std::string what, std::string message, auto edit) {
    auto s = grid_sections();
    edit(s);
    out.push_back({std::move(what), std::move(message), bytes_of(s)});
  };
  using T = fmt::SectionType;
  constexpr std::size_t kSpacing = 20, kCellSize = 0;  // spec/container.md 5.1
  with("zero grid spacing", "spacing", [&](auto& s) { patch(section_of(s, T::kProbeLayout), kSpacing + 4, 0.0f); });
  with("NaN grid spacing", "spacing", [&](auto& s) { patch(section_of(s, T::kProbeLayout), kSpacing, nan); });
  with("zero cell size", "cell_size", [&](auto& s) { patch(section_of(s, T::kStreamingIndex), kCellSize, 0.0f); });
  with("NaN cell size", "cell_size", [&](auto& s) { patch(section_of(s, T::kStreamingIndex), kCellSize, nan); });
  with("NaN occlusion distance", "occlusion_max_distance",
       [&](auto& s) { patch(section_of(s, T::kProbeLayout), 44, nan); });
  with("grid dims", "dims", [&](auto& s) { patch(section_of(s, T::kProbeLayout), 32, std::uint32_t{3}); });
  with("mesh vertex count", "the mesh table has 1000 vertices",
       [&](auto& s) { patch(section_of(s, T::kMeshTable), 12, std::uint32_t{1000}); });
  with("mesh first vertex", "mesh 0",
       [&](auto& s) { patch(section_of(s, T::kMeshTable), 16, std::uint64_t{0xFFFFFFFFFFFFFFFEull}); });
  // record_count x record_size wraps to the payload size (8 x 2^61 = 2^64, and so on).
  with("wrapped occlusion count", "record_count",
       [&](auto& s) { section_of(s, T::kProbeOcclusion).record_count += std::uint64_t{1} << 61; });
  with("wrapped vertex count", "record_count",
       [&](auto& s) { section_of(s, T::kVertexLuminance).record_count += std::uint64_t{1} << 62; });
  with("wrapped probe count", "record_count",
       [&](auto& s) { section_of(s, T::kProbeLayout).record_count += std::uint64_t{1} << 60; });
  with("wrapped cell count", "record_count",
       [&](auto& s) { section_of(s, T::kStreamingIndex).record_count += std::uint64_t{1} << 61; });
  with("probe_sh record size", "record_size", [&](auto& s) { section_of(s, T::kProbeSh).record_size = 12; });
  with("cell count", "cell_count", [&](auto& s) {
    auto& si = section_of(s, T::kStreamingIndex);
    si.data.resize(si.data.size() + sizeof(fmt::StreamingCell));  // a second, empty cell in the table only
    si.record_count = 2;
  });
  return out;
}
}  // namespace

TEST(World, OpenRefusesWhatValidateRejects) {
  ASSERT_TRUE(fmt::validate_memory(bytes_of(grid_sections())).valid);
  auto good = rt::World::from_memory(bytes_of(grid_sections()));
  ASSERT_TRUE(good.ok()) << good.error().message;  // the fixture itself opens
  for (const BrokenFile& f : broken_files()) {
    EXPECT_FALSE(fmt::validate_memory(f.bytes).valid) << f.what << ": the fixture must be one validate rejects";
    auto w = rt::World::from_memory(f.bytes);
    ASSERT_FALSE(w.ok()) << f.what;
    EXPECT_EQ(w.error().code, rt::Errc::kBadContainer) << f.what;
    EXPECT_NE(w.error().message.find(f.message), std::string::npos) << f.what << ": " << w.error().message;
    EXPECT_NE(w.error().message.find("<memory>"), std::string::npos) << f.what << ": " << w.error().message;
  }
  // Through a file the message names the file.
  const std::string path = ::testing::TempDir() + "overcast_world_broken_" + std::to_string(::getpid()) + ".ovc";
  const auto broken = broken_files().front();
  ASSERT_TRUE(fmt::write_file_atomic(path, broken.bytes).ok());
  auto w = rt::World::open(path);
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message.find(path), std::string::npos) << w.error().message;
  std::remove(path.c_str());
}

namespace {
// Two 8 m cells side by side in x, each with 3 valid probes, 1 invalid one and one mesh; mesh 0
// lit by its vertices, mesh 1 by probes. The invalid probes hold a bright SH that must never
// reach the fallback mean.
fmt::BakeData two_cells_with_meshes() {
  fmt::BakeData d;
  d.layout.kind = static_cast<std::uint32_t>(fmt::ProbeLayoutKind::kExplicit);
  d.streaming.cell_size = 8.0f;
  const std::uint32_t vertex_counts[2] = {3, 2};
  for (int c = 0; c < 2; ++c) {
    fmt::StreamingCell sc;
    sc.coord[0] = c;
    sc.first_probe = static_cast<std::uint32_t>(d.probes.size());
    sc.first_mesh = static_cast<std::uint32_t>(c);
    sc.mesh_count = 1;
    sc.first_vertex = d.vertices.size();
    sc.vertex_count = vertex_counts[c];
    for (int k = 0; k < 4; ++k) {
      fmt::ProbePosition pp;
      pp.position[0] = 8.0f * static_cast<float>(c) + 1.0f + 2.0f * static_cast<float>(k % 3);
      pp.position[1] = k == 3 ? 2.0f : 1.0f;  // the invalid probe one row up
      pp.position[2] = 2.0f;
      pp.flags = k == 3 ? 0u : fmt::kProbeValid;
      d.probes.push_back(pp);
      d.probe_sh.push_back(oc::encode_probe_sh(sky(k == 3 ? 50.0f : 1.0f + static_cast<float>(c + k))));
    }
    sc.probe_count = 4;
    sc.bounds_min[0] = 8.0f * static_cast<float>(c) + 1.0f;
    sc.bounds_max[0] = 8.0f * static_cast<float>(c) + 5.0f;
    sc.bounds_min[1] = 1.0f;
    sc.bounds_max[1] = 2.0f;
    sc.bounds_min[2] = sc.bounds_max[2] = 2.0f;
    d.cells.push_back(sc);
    fmt::MeshEntry m;
    m.gltf_node = 10u + static_cast<std::uint32_t>(c);
    m.gltf_mesh = 20u + static_cast<std::uint32_t>(c);
    m.vertex_count = vertex_counts[c];
    m.first_vertex = d.vertices.size();
    m.cell = static_cast<std::uint32_t>(c);
    d.meshes.push_back(m);
    for (std::uint32_t v = 0; v < vertex_counts[c]; ++v) d.vertices.push_back(oc::VertexLuminanceRecord{0x1000u * (v + 1) + 7u * c});
  }
  d.layout.probe_count = static_cast<std::uint32_t>(d.probes.size());
  d.streaming.cell_count = 2;
  d.mesh_lighting = {fmt::MeshLighting::kVertex, fmt::MeshLighting::kProbes};
  return d;
}

std::vector<std::byte> write(const fmt::BakeData& d) {
  auto sections = fmt::bake_sections(d);
  EXPECT_TRUE(sections.ok()) << (sections.ok() ? "" : fmt::to_string(sections.error()));
  if (!sections.ok()) return {};
  auto bytes = fmt::write_container(*sections);
  EXPECT_TRUE(bytes.ok());
  return bytes.ok() ? *bytes : std::vector<std::byte>{};
}

std::unique_ptr<rt::World> open_lazy(const std::vector<std::byte>& bytes) {
  rt::WorldOptions o;
  o.worker_thread = false;
  auto w = rt::World::from_memory(bytes, o);
  EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message);
  return w.ok() ? std::move(*w) : nullptr;
}

// The mean of the decoded SH of the valid probes of `cells`, in binary64 as the World sums them.
oc::Sh3Rgb mean_valid_sh(const fmt::BakeData& d, std::initializer_list<int> cells) {
  double sum[27] = {};
  double n = 0;
  for (int c : cells) {
    const auto& sc = d.cells[static_cast<std::size_t>(c)];
    for (std::uint32_t p = sc.first_probe; p < sc.first_probe + sc.probe_count; ++p) {
      if ((d.probes[p].flags & fmt::kProbeValid) == 0) continue;
      const oc::Sh3Rgb s = oc::decode_probe_sh(d.probe_sh[p]);
      for (int i = 0; i < 9; ++i)
        for (int ch = 0; ch < 3; ++ch) sum[3 * i + ch] += s.c[i][ch];
      n += 1;
    }
  }
  oc::Sh3Rgb m;
  for (int i = 0; i < 9; ++i)
    for (int ch = 0; ch < 3; ++ch) m.c[i][ch] = static_cast<float>(sum[3 * i + ch] / n);
  return m;
}
}  // namespace

// What an engine reads without the format layer: a cell's ranges, a mesh's entry, lighting mode
// and records in place, and which of them are resident, all equal to what was written.
TEST(World, CellsAndMeshesAreTheFilesWithTheirResidency) {
  const fmt::BakeData d = two_cells_with_meshes();
  const auto bytes = write(d);
  auto w = open_lazy(bytes);
  ASSERT_TRUE(w);
  ASSERT_EQ(w->mesh_count(), 2u);
  EXPECT_TRUE(w->resident_cells().empty());
  w->update({2.0f, 1.0f, 2.0f}, 2.0f);  // cell 0 only
  w->wait_idle();
  ASSERT_EQ(std::vector<std::uint32_t>(w->resident_cells().begin(), w->resident_cells().end()),
            std::vector<std::uint32_t>{0});
  for (std::uint32_t c = 0; c < 2; ++c) {
    auto info = w->cell(c);
    ASSERT_TRUE(info.ok());
    const fmt::StreamingCell& sc = d.cells[c];
    EXPECT_EQ(info->coord[0], sc.coord[0]);
    EXPECT_EQ(info->first_probe, sc.first_probe);
    EXPECT_EQ(info->probe_count, sc.probe_count);
    EXPECT_EQ(info->first_mesh, sc.first_mesh);
    EXPECT_EQ(info->mesh_count, sc.mesh_count);
    EXPECT_EQ(info->first_vertex, sc.first_vertex);
    EXPECT_EQ(info->vertex_count, sc.vertex_count);
    EXPECT_EQ(info->resident, c == 0);
    auto m = w->mesh(c);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->entry.gltf_node, d.meshes[c].gltf_node);
    EXPECT_EQ(m->entry.gltf_mesh, d.meshes[c].gltf_mesh);
    EXPECT_EQ(m->entry.cell, c);
    EXPECT_EQ(m->lighting, d.mesh_lighting[c]);
    EXPECT_EQ(m->luminance_version, d.vertex_record_version);
    EXPECT_EQ(m->resident, c == 0);
    ASSERT_EQ(m->vertices.size(), d.meshes[c].vertex_count);
    for (std::size_t v = 0; v < m->vertices.size(); ++v)
      EXPECT_EQ(m->vertices[v].bits, d.vertices[d.meshes[c].first_vertex + v].bits);
    // In place: the records are the container's bytes, not a copy.
    const auto* lo = bytes.data();
    const auto* at = reinterpret_cast<const std::byte*>(m->vertices.data());
    EXPECT_TRUE(at >= lo && at < lo + bytes.size());
  }
  EXPECT_EQ(w->cell(2).error().code, rt::Errc::kInvalidArgument);
  EXPECT_EQ(w->mesh(2).error().code, rt::Errc::kInvalidArgument);
  w->update({12.0f, 1.0f, 2.0f}, 2.0f);  // cell 1 only: cell 0 is evicted
  w->wait_idle();
  EXPECT_FALSE(w->cell(0)->resident);
  EXPECT_TRUE(w->cell(1)->resident);
  EXPECT_FALSE(w->mesh(0)->resident);
  EXPECT_TRUE(w->mesh(1)->resident);
}

// The static lookup is the point query at runtime::static_lookup_point (kStaticLookupFraction of
// the bias off the surface), oriented by the normal, its occlusion tested from the whole bias off
// it and no visible group, with the layout's bias (explicit probes: kStaticNormalBias metres).
TEST(World, StaticSampleIsThePointQueryOffTheSurface) {
  const fmt::BakeData d = two_cells_with_meshes();
  const auto bytes = write(d);
  auto w = open_all(bytes);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->static_normal_bias(), rt::kStaticNormalBias);
  EXPECT_EQ(w->static_normal_bias(), rt::static_normal_bias(w->layout()));
  const glm::vec3 p(4.0f, 0.2f, 2.0f), n = glm::normalize(glm::vec3(0.3f, 1.0f, -0.2f));
  auto s = w->static_sample(p, n);
  rt::WeightOptions o;
  o.visible_group = false;
  o.visibility_from = p + rt::kStaticNormalBias * n;
  auto q = w->sample(p + (rt::kStaticLookupFraction * rt::kStaticNormalBias) * n, n, o);
  ASSERT_TRUE(s.ok() && q.ok());
  for (int i = 0; i < 9; ++i) EXPECT_EQ(s->radiance.c[i], q->radiance.c[i]);
  auto e = w->static_irradiance(p, n);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(*e, rt::irradiance(q->radiance, n));
  // Not the unbiased query: the nearest probes differ.
  auto at = w->irradiance(p, n);
  ASSERT_TRUE(at.ok());
  EXPECT_NE(*e, *at);
}

// An object whose corners no resident probe answers is never black once a cell has loaded: it
// takes the mean of the valid probes of the cells resident (or last resident), stays dirty, and
// gets its own probes when they stream in.
TEST(World, ObjectsWithoutResidentProbesTakeTheResidentMean) {
  const fmt::BakeData d = two_cells_with_meshes();
  const auto bytes = write(d);
  auto w = open_lazy(bytes);
  ASSERT_TRUE(w);
  rt::Obb box;
  box.center = {3.0f, 1.5f, 2.0f};
  box.half_extents = glm::vec3(0.25f);
  const rt::ObjectId id = w->add_object(box).value();
  // Nothing has loaded: no fallback yet, the block holds zeros and stays dirty.
  EXPECT_FALSE(w->has_fallback());
  EXPECT_EQ(w->update_objects(), 1u);
  EXPECT_TRUE(w->atlas().dirty(id));
  // Cell 1 loads, then is evicted: its mean stays as the fallback.
  w->update({12.0f, 1.0f, 2.0f}, 2.0f);
  w->wait_idle();
  ASSERT_TRUE(w->has_fallback());
  const oc::Sh3Rgb mean1 = mean_valid_sh(d, {1});
  for (int i = 0; i < 9; ++i)
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(w->fallback_radiance().c[i][ch], mean1.c[i][ch], 1e-6f);
  w->update({500.0f, 1.0f, 2.0f}, 1.0f);  // nothing near: every cell evicted
  w->wait_idle();
  EXPECT_TRUE(w->resident_cells().empty());
  EXPECT_EQ(w->update_objects(), 1u);
  EXPECT_TRUE(w->atlas().dirty(id));
  for (int k = 0; k < 8; ++k) {
    const oc::Sh3Rgb t = w->atlas().texels()[w->atlas().texel_index(static_cast<std::uint32_t>(w->atlas().block_of(id)), k)];
    for (int i = 0; i < 9; ++i) EXPECT_EQ(t.c[i], w->fallback_radiance().c[i]);
  }
  EXPECT_GT(rt::irradiance(w->atlas().sample(id, box.center).value(), {0, 1, 0}).y, 0.0f);
  // Both cells resident: the mean is over both, and the object gets its own probes.
  w->update_all();
  w->wait_idle();
  const oc::Sh3Rgb mean01 = mean_valid_sh(d, {0, 1});
  for (int i = 0; i < 9; ++i)
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(w->fallback_radiance().c[i][ch], mean01.c[i][ch], 1e-6f);
  EXPECT_EQ(w->update_objects(), 1u);
  EXPECT_FALSE(w->atlas().dirty(id));
  const glm::vec3 c0 = rt::obb_corner(box, 0);
  auto s = w->sample(c0, glm::normalize(c0 - box.center));
  ASSERT_TRUE(s.ok());
  const oc::Sh3Rgb t0 = w->atlas().texels()[w->atlas().texel_index(static_cast<std::uint32_t>(w->atlas().block_of(id)), 0)];
  for (int i = 0; i < 9; ++i) EXPECT_EQ(t0.c[i], s->radiance.c[i]);
  EXPECT_EQ(w->update_objects(), 0u);
}

// Per frame, the blocks to upload are those of the objects that moved, once each.
TEST(World, ChangedBlocksAreTheObjectsThatMoved) {
  const auto bytes = sealed_box(true);
  auto w = open_all(bytes);
  ASSERT_TRUE(w);
  std::vector<rt::ObjectId> ids;
  for (int i = 0; i < 5; ++i) {
    rt::Obb b;
    b.center = {-5.0f + 2.0f * i, 2.0f, 6.0f};
    b.half_extents = {0.3f, 0.5f, 0.2f};
    ids.push_back(w->add_object(b).value());
  }
  std::vector<std::uint32_t> changed;
  EXPECT_EQ(w->update_objects(), 5u);
  w->take_changed_blocks(changed);
  EXPECT_EQ(changed.size(), 5u);
  std::mt19937 rng(7);
  for (int frame = 0; frame < 40; ++frame) {
    std::set<std::uint32_t> moved;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (rng() % 3 != 0) continue;
      rt::Obb b = *w->atlas().box(ids[i]);
      b.center.y += 0.01f * static_cast<float>(1 + frame);
      ASSERT_TRUE(w->set_object_box(ids[i], b).ok());
      moved.insert(static_cast<std::uint32_t>(w->atlas().block_of(ids[i])));
    }
    EXPECT_EQ(w->update_objects(), moved.size());
    w->take_changed_blocks(changed);
    EXPECT_EQ(std::set<std::uint32_t>(changed.begin(), changed.end()), moved);
    EXPECT_EQ(changed.size(), moved.size());
  }
}

// The engine loop with the worker on (also under ThreadSanitizer): a camera flies through the
// sealed-box level's cells under a budget that holds a few of them while objects move; every
// frame stays within the budget, uploads only the blocks of objects that were evaluated, and
// every static lookup that answers is finite and non-negative.
TEST(World, EngineLoopWithTheWorkerOnStaysInBudget) {
  const auto bytes = sealed_box(true);
  rt::WorldOptions o;
  o.worker_thread = true;
  o.atlas_blocks = 8;
  std::uint64_t fixed = 0, cell_max = 0;
  {
    auto probe = open_all(bytes);
    ASSERT_TRUE(probe);
    fixed = rt::Residency::total(probe->residency().fixed);
    for (std::uint32_t c = 0; c < probe->cell_count(); ++c)
      cell_max = std::max(cell_max, rt::Residency::total(probe->cell_residency(c).bytes));
    // open_all's atlas is the default size: count this World's instead.
    fixed -= probe->residency().fixed[rt::Residency::kAtlas];
    fixed += rt::VolumeAtlas::bytes_for(o.atlas_blocks);
  }
  o.budget_bytes = fixed + 3 * cell_max;
  auto opened = rt::World::from_memory(bytes, o);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  rt::World& w = **opened;
  std::vector<rt::ObjectId> ids;
  for (int i = 0; i < 4; ++i) {
    rt::Obb b;
    b.center = {-6.0f + 3.0f * i, 1.0f, 0.0f};
    b.half_extents = glm::vec3(0.3f);
    ids.push_back(w.add_object(b).value());
  }
  std::vector<std::uint32_t> changed;
  std::size_t answered = 0;
  for (int frame = 0; frame < 300; ++frame) {
    const float t = static_cast<float>(frame) / 300.0f;
    const glm::vec3 eye(-7.0f + 14.0f * t, 1.0f, 7.0f * std::sin(6.28f * t));
    w.update(eye, 6.0f);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if ((frame + static_cast<int>(i)) % 5 != 0) continue;
      rt::Obb b = *w.atlas().box(ids[i]);
      b.center.z = 3.0f * std::sin(0.1f * static_cast<float>(frame + static_cast<int>(i)));
      ASSERT_TRUE(w.set_object_box(ids[i], b).ok());
    }
    const std::uint64_t before = w.atlas().stats().evaluations;
    const std::size_t evaluated = w.update_objects();
    EXPECT_EQ(w.atlas().stats().evaluations - before, evaluated);
    w.take_changed_blocks(changed);
    EXPECT_EQ(changed.size(), evaluated);
    const rt::StreamingStats st = w.streaming().stats();
    ASSERT_LE(st.resident_bytes, o.budget_bytes) << "frame " << frame;
    for (std::uint32_t c : w.resident_cells()) ASSERT_TRUE(w.cell(c)->resident);
    auto e = w.static_irradiance(eye - glm::vec3(0.0f, 0.5f, 0.0f), {0, 1, 0});
    if (e) {
      ++answered;
      ASSERT_TRUE(std::isfinite(e->x) && e->x >= 0.0f && e->y >= 0.0f && e->z >= 0.0f);
    }
    if (frame % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // let loads land
  }
  w.wait_idle();
  EXPECT_GT(answered, 0u);
  EXPECT_LE(w.streaming().stats().peak_bytes, o.budget_bytes);  // at every instant, not only at frame ends
}
