// `overcast generate city` end to end: the file it writes is scenes::city's, the same arguments
// write the same bytes, --json reports what was written, and bad arguments or an unwritable
// output give the documented exit codes with nothing written.
#include <gtest/gtest.h>

#include <overcast/baker/scene.hpp>
#include <overcast/scenes/city.hpp>

#include "e2e_support.hpp"

namespace overcast::clitest {
namespace {

TEST(CliGenerateE2E, WritesTheCityOfTheOptions) {
  const std::string dir = scratch_dir("generate");
  auto r = run_overcast("generate city --blocks 2,1 --seed 9 -o " + quote(dir + "a.gltf") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = r.json();
  scenes::CityOptions o;
  o.blocks_x = 2;
  o.blocks_z = 1;
  o.seed = 9;
  const baker::Scene expected = scenes::city(o);
  EXPECT_EQ(j["meshes"], expected.meshes.size());
  EXPECT_EQ(j["vertices"], expected.vertex_count());
  EXPECT_EQ(j["triangles"], expected.triangle_count());
  EXPECT_EQ(j["buildings"], 8);
  EXPECT_EQ(j["bytes"], file_size(dir + "a.gltf"));
  auto loaded = baker::load_gltf(dir + "a.gltf");
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->vertex_count(), expected.vertex_count());
  ASSERT_EQ(run_overcast("generate city --blocks 2,1 --seed 9 -o " + quote(dir + "b.gltf")).exit_code, 0);
  EXPECT_EQ(read_text(dir + "a.gltf"), read_text(dir + "b.gltf"));
}

TEST(CliGenerateE2E, RefusesBadArgumentsAndWritesNothing) {
  const std::string dir = scratch_dir("generate_bad");
  for (const std::string blocks : {"0,1", "1", "1,2,3", "x,1", "65,1", "-1,2"}) {
    auto r = run_overcast("generate city --blocks " + blocks + " -o " + quote(dir + "c.gltf"));
    EXPECT_EQ(r.exit_code, 2) << blocks << ": " << r.err;
    EXPECT_NE(r.err.find("--blocks"), std::string::npos) << r.err;
  }
  auto storeys = run_overcast("generate city --min-storeys 5 --max-storeys 3 -o " + quote(dir + "c.gltf"));
  EXPECT_EQ(storeys.exit_code, 2);
  EXPECT_NE(storeys.err.find("--min-storeys"), std::string::npos) << storeys.err;
  EXPECT_FALSE(exists(dir + "c.gltf"));
  // A folder that does not exist: an I/O failure, named.
  auto io = run_overcast("generate city --blocks 1,1 -o " + quote(dir + "missing/c.gltf") + " --json");
  EXPECT_EQ(io.exit_code, 1);
  EXPECT_NE(io.err.find("missing/c.gltf"), std::string::npos) << io.err;
  EXPECT_TRUE(io.json()["output"].is_null());
  EXPECT_FALSE(exists(dir + "missing/c.gltf"));
}

}  // namespace
}  // namespace overcast::clitest
