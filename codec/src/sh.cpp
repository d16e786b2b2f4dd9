#include <overcast/codec/sh.hpp>

namespace overcast::codec {

Sh3 sh3_basis(const glm::vec3& d) {
  const float x = d.x, y = d.y, z = d.z;
  Sh3 b;
  b.c[0] = 0.282094791773878f;
  b.c[1] = -0.488602511902920f * y;
  b.c[2] = 0.488602511902920f * z;
  b.c[3] = -0.488602511902920f * x;
  b.c[4] = 1.092548430592079f * x * y;
  b.c[5] = -1.092548430592079f * y * z;
  b.c[6] = 0.315391565252520f * (3.0f * z * z - 1.0f);
  b.c[7] = -1.092548430592079f * x * z;
  b.c[8] = 0.546274215296040f * (x * x - y * y);
  return b;
}

float sh3_evaluate(const Sh3& f, const glm::vec3& d) {
  const Sh3 b = sh3_basis(d);
  float s = 0.0f;
  for (int i = 0; i < kSh3Count; ++i) s += f.c[i] * b.c[i];
  return s;
}

glm::vec3 sh3_evaluate(const Sh3Rgb& f, const glm::vec3& d) {
  const Sh3 b = sh3_basis(d);
  glm::vec3 s(0.0f);
  for (int i = 0; i < kSh3Count; ++i) s += f.c[i] * b.c[i];
  return s;
}

namespace {
constexpr std::array<float, kSh3Count> kCosine = {
    kShCosineBand0, kShCosineBand1, kShCosineBand1, kShCosineBand1, kShCosineBand2,
    kShCosineBand2, kShCosineBand2, kShCosineBand2, kShCosineBand2};
}  // namespace

float sh3_irradiance(const Sh3& radiance, const glm::vec3& n) {
  const Sh3 b = sh3_basis(n);
  float s = 0.0f;
  for (int i = 0; i < kSh3Count; ++i) s += kCosine[i] * radiance.c[i] * b.c[i];
  return s;
}

glm::vec3 sh3_irradiance(const Sh3Rgb& radiance, const glm::vec3& n) {
  const Sh3 b = sh3_basis(n);
  glm::vec3 s(0.0f);
  for (int i = 0; i < kSh3Count; ++i) s += radiance.c[i] * (kCosine[i] * b.c[i]);
  return s;
}

void sh3_accumulate(Sh3Rgb& acc, const glm::vec3& d, const glm::vec3& value, float weight) {
  const Sh3 b = sh3_basis(d);
  for (int i = 0; i < kSh3Count; ++i) acc.c[i] += value * (weight * b.c[i]);
}

void sh3_accumulate(Sh3& acc, const glm::vec3& d, float value, float weight) {
  const Sh3 b = sh3_basis(d);
  for (int i = 0; i < kSh3Count; ++i) acc.c[i] += value * weight * b.c[i];
}

Sh3 sh3_luminance(const Sh3Rgb& f) {
  Sh3 out;
  for (int i = 0; i < kSh3Count; ++i) out.c[i] = luminance(f.c[i]);
  return out;
}

}  // namespace overcast::codec
