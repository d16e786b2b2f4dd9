// A tiny engine-side consumer of the installed overcast package.
#include <cmath>
#include <cstdio>

#include <overcast/codec/sh.hpp>
#include <overcast/format/version.hpp>
#include <overcast/version.hpp>

int main() {
  overcast::codec::Sh3 sky;
  sky.c[0] = std::sqrt(4.0f * overcast::codec::kPi);
  const float e = overcast::codec::sh3_irradiance(sky, {0.0f, 1.0f, 0.0f});
  std::printf("overcast %s, container %d.%d, E=%f\n", overcast::kToolVersion,
              overcast::format::kContainerVersionMajor, overcast::format::kContainerVersionMinor,
              static_cast<double>(e));
  return std::fabs(e - overcast::codec::kPi) < 1e-4f ? 0 : 1;
}
