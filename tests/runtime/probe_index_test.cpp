// Nearest-probe queries of the kd-tree against brute force, including invalid probes, merged
// queries over several cells and degenerate layouts (duplicates, planar grids).
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <vector>

#include <overcast/runtime/probe_index.hpp>

namespace rt = overcast::runtime;
namespace fmt = overcast::format;

namespace {
// Brute force written here, independent of the runtime's linear helper: sort all valid probes.
std::vector<rt::ProbeNeighbor> brute(const std::vector<fmt::ProbePosition>& probes, std::uint32_t first,
                                     glm::vec3 p, std::size_t k) {
  std::vector<rt::ProbeNeighbor> all;
  for (std::size_t i = 0; i < probes.size(); ++i) {
    if (!(probes[i].flags & fmt::kProbeValid)) continue;
    const double dx = probes[i].position[0] - p.x, dy = probes[i].position[1] - p.y, dz = probes[i].position[2] - p.z;
    all.push_back({first + static_cast<std::uint32_t>(i), static_cast<float>(dx * dx + dy * dy + dz * dz)});
  }
  std::sort(all.begin(), all.end(), [](auto a, auto b) {
    return a.distance2 != b.distance2 ? a.distance2 < b.distance2 : a.probe < b.probe;
  });
  if (all.size() > k) all.resize(k);
  return all;
}

std::vector<fmt::ProbePosition> random_probes(std::mt19937& rng, std::size_t n, float extent, float invalid_rate) {
  std::uniform_real_distribution<float> u(0.0f, extent), v(0.0f, 1.0f);
  std::vector<fmt::ProbePosition> out(n);
  for (auto& p : out) {
    p.position[0] = u(rng);
    p.position[1] = u(rng) * 0.5f;
    p.position[2] = u(rng);
    p.flags = v(rng) < invalid_rate ? 0u : fmt::kProbeValid;
  }
  return out;
}

void expect_same(const std::vector<rt::ProbeNeighbor>& want, std::span<const rt::ProbeNeighbor> got, int q) {
  ASSERT_EQ(want.size(), got.size()) << "query " << q;
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(want[i].probe, got[i].probe) << "query " << q << " rank " << i;
    EXPECT_FLOAT_EQ(want[i].distance2, got[i].distance2) << "query " << q << " rank " << i;
  }
}
}  // namespace

TEST(ProbeIndex, MatchesBruteForceOnRandomProbes) {
  std::mt19937 rng(42);
  for (std::size_t n : {0u, 1u, 5u, 11u, 12u, 100u, 2000u}) {
    auto probes = random_probes(rng, n, 30.0f, 0.2f);
    rt::ProbeIndex index;
    index.build(probes, 1000);
    EXPECT_LE(index.heap_bytes(), rt::ProbeIndex::bytes_for(n));
    std::uniform_real_distribution<float> q(-10.0f, 40.0f);
    for (int i = 0; i < 300; ++i) {
      const glm::vec3 p(q(rng), q(rng), q(rng));
      rt::NeighborList got;
      index.query(p, got);
      expect_same(brute(probes, 1000, p, rt::kProbeQueryCount), got.items(), i);
      rt::NeighborList lin;
      rt::nearest_probes_linear(probes, 1000, p, lin);
      expect_same(brute(probes, 1000, p, rt::kProbeQueryCount), lin.items(), i);
    }
  }
}

TEST(ProbeIndex, MergedCellQueriesEqualOneQueryOverTheUnion) {
  std::mt19937 rng(7);
  auto a = random_probes(rng, 300, 20.0f, 0.1f);
  auto b = random_probes(rng, 300, 20.0f, 0.1f);
  for (auto& p : b) p.position[0] += 15.0f;  // overlapping neighbour cell
  std::vector<fmt::ProbePosition> all = a;
  all.insert(all.end(), b.begin(), b.end());
  rt::ProbeIndex ia, ib;
  ia.build(a, 0);
  ib.build(b, static_cast<std::uint32_t>(a.size()));
  std::uniform_real_distribution<float> q(0.0f, 35.0f);
  for (int i = 0; i < 500; ++i) {
    const glm::vec3 p(q(rng), q(rng) * 0.5f, q(rng));
    rt::NeighborList got;
    ia.query(p, got);
    ib.query(p, got);
    expect_same(brute(all, 0, p, rt::kProbeQueryCount), got.items(), i);
  }
}

TEST(ProbeIndex, RegularGridWithDuplicatesMatchesBruteForce) {
  // A planar grid (many equal coordinates and exact distance ties) plus duplicated positions.
  std::vector<fmt::ProbePosition> probes;
  for (int z = 0; z < 12; ++z)
    for (int x = 0; x < 12; ++x) probes.push_back({{float(x), 1.0f, float(z)}, fmt::kProbeValid});
  for (int i = 0; i < 20; ++i) probes.push_back(probes[static_cast<std::size_t>(i) * 7]);
  rt::ProbeIndex index;
  index.build(probes, 0);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> q(-2.0f, 14.0f);
  for (int i = 0; i < 400; ++i) {
    // Half the queries on lattice points, where ties are exact.
    glm::vec3 p = (i % 2) ? glm::vec3(q(rng), q(rng) * 0.2f, q(rng))
                          : glm::vec3(float(i % 12), 1.0f, float((i / 12) % 12));
    rt::NeighborList got;
    index.query(p, got);
    expect_same(brute(probes, 0, p, rt::kProbeQueryCount), got.items(), i);
  }
}

TEST(ProbeIndex, SkipsNonFinitePositions) {
  std::vector<fmt::ProbePosition> probes = {{{0, 0, 0}, fmt::kProbeValid},
                                            {{std::numeric_limits<float>::quiet_NaN(), 0, 0}, fmt::kProbeValid},
                                            {{1, 0, 0}, fmt::kProbeValid}};
  rt::ProbeIndex index;
  index.build(probes, 0);
  EXPECT_EQ(index.size(), 2u);
  rt::NeighborList got;
  index.query({0.9f, 0, 0}, got);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got.items()[0].probe, 2u);
  EXPECT_EQ(got.items()[1].probe, 0u);
}
