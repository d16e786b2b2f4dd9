// Sharded bakes end to end (spec/shard.md): `bake --shard K/N` and `merge`. The merge of the N
// shards is the single-run bake's file byte for byte (any file order, any thread count), and merge
// refuses, with a message naming the file(s) and nothing written, shards of another scene, other
// settings, another seed or another N (exit 4), a gap or an overlap (exit 4), and a corrupt,
// truncated or non-shard file (exit 2).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "e2e_support.hpp"

namespace overcast::clitest {
namespace {

const std::string kSample = std::string(OVERCAST_SOURCE_DIR) + "/samples/box_on_ground.gltf";
const std::string kBase = " --spacing 1 --occlusion-rays 8 --bounces 1 --cell 2";
const std::string kArgs = kBase + " --rays 8 --seed 3";

std::string bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

class CliMergeE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = scratch_dir("merge");
    auto bake = [](const std::string& scene, const std::string& out, const std::string& extra,
                   const std::string& settings = kArgs) {
      auto r = run_overcast("bake " + quote(scene) + " -o " + quote(dir_ + out) + settings + extra);
      ASSERT_EQ(r.exit_code, 0) << out << ": " << r.err;
    };
    bake(kSample, "single.ovc", " --threads 2");
    for (int k = 0; k < 3; ++k) bake(kSample, shard(k), " --threads 2 --shard " + std::to_string(k) + "/3");
    bake(kSample, "seed.ovcs", " --shard 1/3", kBase + " --rays 8 --seed 4");  // another seed
    bake(kSample, "rays.ovcs", " --shard 1/3", kBase + " --rays 9 --seed 3");  // another setting
    bake(kSample, "n2.ovcs", " --shard 1/2");                 // another N
    // The same scene file name with other bytes (one more space at the end): another scene hash.
    std::filesystem::create_directories(dir_ + "other");
    write_bytes(dir_ + "other/box_on_ground.gltf", bytes_of(kSample) + " ");
    bake(dir_ + "other/box_on_ground.gltf", "scene.ovcs", " --shard 1/3");
  }
  static std::string shard(int k) { return "s" + std::to_string(k) + ".ovcs"; }
  static std::string path(const std::string& name) { return quote(dir_ + name); }
  /// merge FILES -o out.ovc: the run, with the output checked to be absent on failure.
  static RunResult merge(const std::string& files, const std::string& out = "merged.ovc") {
    std::filesystem::remove(dir_ + out);
    auto r = run_overcast("merge " + files + " -o " + path(out));
    if (r.exit_code != 0) {
      EXPECT_FALSE(exists(dir_ + out)) << "a refused merge wrote its output";
    }
    return r;
  }
  /// merge FILES must fail with `exit_code` and a message holding every one of `parts`.
  static void expect_refused(const std::string& files, int exit_code,
                             std::initializer_list<std::string> parts) {
    auto r = merge(files);
    EXPECT_EQ(r.exit_code, exit_code) << r.err;
    for (const std::string& part : parts)
      EXPECT_NE(r.err.find(part), std::string::npos) << "no '" << part << "' in: " << r.err;
  }
  static std::string dir_;
};
std::string CliMergeE2E::dir_;

TEST_F(CliMergeE2E, MergedShardsAreTheSingleRunBakeByteForByte) {
  // Shuffled order: the files say which shard they are.
  auto r = run_overcast("merge " + path(shard(2)) + " " + path(shard(0)) + " " + path(shard(1)) + " -o " +
                        path("merged.ovc") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.json()["shards"].get<int>(), 3);
  const std::string single = bytes_of(dir_ + "single.ovc");
  ASSERT_FALSE(single.empty());
  EXPECT_TRUE(bytes_of(dir_ + "merged.ovc") == single) << "merged file differs from the single-run bake";
  // Every probe is in one shard; each shard has some (the scene spans several cells).
  std::uint64_t probes = 0;
  for (int k = 0; k < 3; ++k) {
    auto b = run_overcast("bake " + quote(kSample) + " -o " + path("t" + shard(k)) + kArgs + " --threads 1 --shard " +
                          std::to_string(k) + "/3 --json");
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_GT(b.json()["probes"].get<std::uint64_t>(), 0u) << "shard " << k << " is empty";
    probes += b.json()["probes"].get<std::uint64_t>();
    // A shard's bytes do not depend on the thread count either.
    EXPECT_TRUE(bytes_of(dir_ + "t" + shard(k)) == bytes_of(dir_ + shard(k))) << "shard " << k << " with 1 thread differs";
  }
  EXPECT_EQ(probes, r.json()["probes"].get<std::uint64_t>());
}

TEST_F(CliMergeE2E, RefusesShardsOfAnotherSeed) {
  expect_refused(path(shard(0)) + " " + path("seed.ovcs") + " " + path(shard(2)), 4,
                 {"seed", "seed.ovcs"});
}

TEST_F(CliMergeE2E, RefusesShardsOfOtherSettings) {
  expect_refused(path(shard(0)) + " " + path("rays.ovcs") + " " + path(shard(2)), 4,
                 {"settings differ (rays 8 vs 9)", "rays.ovcs"});
}

TEST_F(CliMergeE2E, RefusesShardsOfAnotherScene) {
  expect_refused(path(shard(0)) + " " + path("scene.ovcs") + " " + path(shard(2)), 4,
                 {"scene hash", "scene.ovcs"});
}

TEST_F(CliMergeE2E, RefusesShardsOfAnotherShardCount) {
  expect_refused(path(shard(0)) + " " + path("n2.ovcs"), 4, {"shard count differs", "1/2"});
}

TEST_F(CliMergeE2E, RefusesAGap) {
  expect_refused(path(shard(0)) + " " + path(shard(2)), 4, {"gap: 1 of 3 shards missing (1/3)"});
}

TEST_F(CliMergeE2E, RefusesAnOverlap) {
  std::filesystem::copy_file(dir_ + shard(1), dir_ + "copy.ovcs", std::filesystem::copy_options::overwrite_existing);
  expect_refused(
      path(shard(0)) + " " + path(shard(1)) + " " + path("copy.ovcs") + " " + path(shard(2)), 4,
      {"overlap", "s1.ovcs and " + dir_ + "copy.ovcs are both shard 1/3"});
}

TEST_F(CliMergeE2E, RefusesCorruptTruncatedAndNonShardFiles) {
  const std::string good = bytes_of(dir_ + shard(1));
  ASSERT_GT(good.size(), 8192u);
  // A flipped byte inside a section: the section hash catches it.
  std::string flipped = good;
  flipped[4096 + 40] = static_cast<char>(flipped[4096 + 40] ^ 0x5a);
  write_bytes(dir_ + "flipped.ovcs", flipped);
  expect_refused(path(shard(0)) + " " + path("flipped.ovcs") + " " + path(shard(2)), 2,
                 {"flipped.ovcs: not a valid shard file"});

  write_bytes(dir_ + "short.ovcs", good.substr(0, good.size() / 2));
  expect_refused(path(shard(0)) + " " + path("short.ovcs") + " " + path(shard(2)), 2,
                 {"short.ovcs: not a valid shard file"});

  // A level is not a shard.
  expect_refused(path(shard(0)) + " " + path("single.ovc") + " " + path(shard(2)), 2,
                 {"single.ovc: not a valid shard file: no shard_header section"});

  expect_refused(path(shard(0)) + " " + path("missing.ovcs"), 2, {"missing.ovcs"});
}

TEST_F(CliMergeE2E, JsonRefusalAndBadShardArguments) {
  auto r = run_overcast("merge " + path(shard(0)) + " -o " + path("j.ovc") + " --json");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.json()["error"].get<std::string>().find("gap"), std::string::npos);
  EXPECT_TRUE(r.json()["output"].is_null());
  EXPECT_FALSE(exists(dir_ + "j.ovc"));
  for (const char* bad : {"3/3", "1/0", "x", "1/", "/2", "-1/2", "1/2/3"}) {
    auto b = run_overcast("bake " + quote(kSample) + " -o " + path("bad.ovcs") + kArgs + " --shard " + quote(bad));
    EXPECT_EQ(b.exit_code, 2) << bad << ": " << b.err;
    EXPECT_NE(b.err.find("--shard"), std::string::npos) << bad << ": " << b.err;
    EXPECT_FALSE(exists(dir_ + "bad.ovcs"));
  }
}

}  // namespace
}  // namespace overcast::clitest
