// The generated GLSL constants header carries exactly the C++ values (the shaders cannot drift
// from the CPU code), and the generator handles what it must skip.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include <overcast/codec/constants_occlusion.hpp>
#include <overcast/codec/constants_probe_sh.hpp>
#include <overcast/render/constants_shading.hpp>

namespace overcast::vulkan {
using namespace overcast::render;  // NOLINT: the backends implement the render module
namespace {

std::map<std::string, std::string> parse_glsl_constants(const std::string& text) {
  std::map<std::string, std::string> out;
  const std::regex line(R"(const (float|int|uint|bool) (k\w+) = \w+\((.*)\);)");
  std::istringstream in(text);
  std::string l;
  std::smatch m;
  while (std::getline(in, l))
    if (std::regex_match(l, m, line)) out[m[2]] = m[3];
  return out;
}

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(ShaderConstants, GeneratedHeaderMatchesCppValues) {
  const std::string text = read(std::string(OVERCAST_SHADER_GEN_DIR) + "/glsl/overcast_constants.glsl");
  ASSERT_FALSE(text.empty()) << "generated header missing";
  const auto c = parse_glsl_constants(text);
  auto num = [&](const char* name) {
    auto it = c.find(name);
    EXPECT_NE(it, c.end()) << name << " missing from the GLSL header";
    return it == c.end() ? -1e30 : std::strtod(it->second.c_str(), nullptr);
  };
  EXPECT_FLOAT_EQ(num("kDominantLightNorm"), codec::kDominantLightNorm);
  EXPECT_FLOAT_EQ(num("kDominantIntensityScale"), codec::kDominantIntensityScale);
  EXPECT_FLOAT_EQ(num("kDominantBand1Weight"), codec::kDominantBand1Weight);
  EXPECT_FLOAT_EQ(num("kDominantBand2Weight"), codec::kDominantBand2Weight);
  // The codec's constants reach the shaders too (runtime deringing curve, occlusion record).
  EXPECT_FLOAT_EQ(num("kRuntimeDeringCosLo"), codec::kRuntimeDeringCosLo);
  EXPECT_FLOAT_EQ(num("kRuntimeDeringCosHi"), codec::kRuntimeDeringCosHi);
  EXPECT_EQ(num("kOcclusionSfBits"), codec::kOcclusionSfBits);
  EXPECT_FLOAT_EQ(num("kConeStartDistance"), kConeStartDistance);
  EXPECT_FLOAT_EQ(num("kConeNormalBias"), kConeNormalBias);
  EXPECT_EQ(num("kAtlasBlockTexels"), kAtlasBlockTexels);
  EXPECT_EQ(num("kAtlasBlocksPerRow"), kAtlasBlocksPerRow);
  EXPECT_EQ(num("kAtlasTextures"), kAtlasTextures);
}

TEST(ShaderConstants, GeneratorSkipsWhatGlslCannotExpress) {
  const std::string dir = std::string(OVERCAST_BINARY_DIR) + "/tests/render/vulkan";
  const std::string in = dir + "/constants_fixture.hpp", out = dir + "/constants_fixture.glsl";
  {
    std::ofstream f(in);
    f << "inline constexpr float kA = 1.5f;\n"
         "inline constexpr double kB = 2.0 * kA;\n"
         "inline constexpr std::uint32_t kC = 1u << 24;\n"
         "inline constexpr std::uint64_t kD = 8ull;\n"
         "inline constexpr float kE = static_cast<float>(kA);\n"
         "inline constexpr float kF = kUnknown * 2.0f;\n"
         "inline constexpr int kG = -3;\n"
         "constexpr float kH = 1.0e-3f;  // trailing comment\n"
         "int not_a_constant = 4;\n";
  }
  const std::string cmd = "cmake \"-DINPUTS=" + in + "|" + dir + "/does_not_exist.hpp\" -DOUTPUT=" + out + " -P " +
                          std::string(OVERCAST_SOURCE_DIR) + "/cmake/GenerateShaderConstants.cmake";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string text = read(out);
  const auto c = parse_glsl_constants(text);
  EXPECT_EQ(c.at("kA"), "1.5f");
  EXPECT_EQ(c.at("kB"), "2.0 * kA");
  EXPECT_EQ(c.at("kC"), "1u << 24");
  EXPECT_EQ(c.at("kG"), "-3");
  EXPECT_EQ(c.at("kH"), "1.0e-3f");
  EXPECT_EQ(c.count("kD"), 0u);
  EXPECT_EQ(c.count("kE"), 0u);
  EXPECT_EQ(c.count("kF"), 0u);
  EXPECT_NE(text.find("// skipped kD"), std::string::npos);
  EXPECT_NE(text.find("// skipped kF"), std::string::npos);
  EXPECT_NE(text.find("not present"), std::string::npos);
  EXPECT_EQ(text.find("not_a_constant"), std::string::npos);
}

}  // namespace
}  // namespace overcast::vulkan
