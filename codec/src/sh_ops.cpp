// Linear SH3 operations: cosine convolution, zonal rotation, the triple product and the
// hemisphere mask (spec/lighting.md, sections 3-4).
#include <cmath>

#include <overcast/codec/sh_ops.hpp>

namespace overcast::codec {
namespace {

// The basis as polynomials in (x, y, z): each Y_i is at most two monomials k x^a y^b z^c. The
// tensor is integrated exactly from these at compile time, so it carries no quadrature error
// and cannot drift from sh3_basis() without the tensor test noticing.
struct Monomial {
  double k;
  int a, b, c;
};
struct BasisPolynomial {
  Monomial term[2];
  int count;
};

constexpr double kY00 = 0.28209479177387814;  // sqrt(1 / (4 pi))
constexpr double kY1 = 0.48860251190291992;   // sqrt(3 / (4 pi))
constexpr double kY2a = 1.0925484305920792;   // sqrt(15 / (4 pi))
constexpr double kY20 = 0.31539156525252005;  // sqrt(5 / (16 pi))
constexpr double kY22 = 0.54627421529603959;  // sqrt(15 / (16 pi))
constexpr double kPiD = 3.14159265358979323846;

constexpr BasisPolynomial kBasis[kSh3Count] = {
    {{{kY00, 0, 0, 0}, {0, 0, 0, 0}}, 1},
    {{{-kY1, 0, 1, 0}, {0, 0, 0, 0}}, 1},
    {{{kY1, 0, 0, 1}, {0, 0, 0, 0}}, 1},
    {{{-kY1, 1, 0, 0}, {0, 0, 0, 0}}, 1},
    {{{kY2a, 1, 1, 0}, {0, 0, 0, 0}}, 1},
    {{{-kY2a, 0, 1, 1}, {0, 0, 0, 0}}, 1},
    {{{3.0 * kY20, 0, 0, 2}, {-kY20, 0, 0, 0}}, 2},
    {{{-kY2a, 1, 0, 1}, {0, 0, 0, 0}}, 1},
    {{{kY22, 2, 0, 0}, {-kY22, 0, 2, 0}}, 2},
};

constexpr double double_factorial(int n) {  // n!! with (-1)!! = 0!! = 1
  double r = 1.0;
  for (int i = n; i > 1; i -= 2) r *= i;
  return r;
}

// Integral of x^a y^b z^c over the unit sphere (zero unless every power is even).
constexpr double sphere_monomial_integral(int a, int b, int c) {
  if (a % 2 != 0 || b % 2 != 0 || c % 2 != 0) return 0.0;
  return 4.0 * kPiD * double_factorial(a - 1) * double_factorial(b - 1) *
         double_factorial(c - 1) / double_factorial(a + b + c + 1);
}

constexpr double triple_integral(int i, int j, int k) {
  double s = 0.0;
  for (int p = 0; p < kBasis[i].count; ++p)
    for (int q = 0; q < kBasis[j].count; ++q)
      for (int r = 0; r < kBasis[k].count; ++r) {
        const Monomial& u = kBasis[i].term[p];
        const Monomial& v = kBasis[j].term[q];
        const Monomial& w = kBasis[k].term[r];
        s += u.k * v.k * w.k * sphere_monomial_integral(u.a + v.a + w.a, u.b + v.b + w.b, u.c + v.c + w.c);
      }
  return s;
}

constexpr bool is_nonzero(double v) { return v > 1e-12 || v < -1e-12; }

constexpr int count_nonzero() {
  int n = 0;
  for (int i = 0; i < kSh3Count; ++i)
    for (int j = 0; j < kSh3Count; ++j)
      for (int k = 0; k < kSh3Count; ++k) n += is_nonzero(triple_integral(i, j, k)) ? 1 : 0;
  return n;
}

constexpr std::array<ShTripleEntry, kSh3TripleCount> build_tensor() {
  std::array<ShTripleEntry, kSh3TripleCount> t{};
  std::size_t n = 0;
  for (int i = 0; i < kSh3Count; ++i)
    for (int j = 0; j < kSh3Count; ++j)
      for (int k = 0; k < kSh3Count; ++k) {
        const double v = triple_integral(i, j, k);
        if (is_nonzero(v))
          t[n++] = ShTripleEntry{static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(j),
                                 static_cast<std::uint8_t>(k), static_cast<float>(v)};
      }
  return t;
}

static_assert(count_nonzero() == static_cast<int>(kSh3TripleCount),
              "the SH3 triple-product tensor has 83 non-zero ordered entries (Sloan 2008)");
constexpr std::array<ShTripleEntry, kSh3TripleCount> kTensor = build_tensor();

// The hemisphere mask has no band 2, so masking only needs the entries with j in bands 0-1.
constexpr std::size_t count_low_j() {
  std::size_t n = 0;
  for (const ShTripleEntry& e : kTensor) n += e.j < 4 ? 1 : 0;
  return n;
}
constexpr std::array<ShTripleEntry, count_low_j()> build_mask_tensor() {
  std::array<ShTripleEntry, count_low_j()> t{};
  std::size_t n = 0;
  for (const ShTripleEntry& e : kTensor)
    if (e.j < 4) t[n++] = e;
  return t;
}
constexpr auto kMaskTensor = build_mask_tensor();

constexpr std::array<float, kSh3Count> kCosine = {
    kShCosineBand0, kShCosineBand1, kShCosineBand1, kShCosineBand1, kShCosineBand2,
    kShCosineBand2, kShCosineBand2, kShCosineBand2, kShCosineBand2};

}  // namespace

std::span<const ShTripleEntry, kSh3TripleCount> sh3_triple_product_tensor() { return kTensor; }

Sh3 sh3_convolve_cosine(const Sh3& radiance) {
  Sh3 out;
  for (int i = 0; i < kSh3Count; ++i) out.c[i] = kCosine[i] * radiance.c[i];
  return out;
}

Sh3Rgb sh3_convolve_cosine(const Sh3Rgb& radiance) {
  Sh3Rgb out;
  for (int i = 0; i < kSh3Count; ++i) out.c[i] = kCosine[i] * radiance.c[i];
  return out;
}

Sh3 sh3_rotate_zonal(const glm::vec3& zonal, const glm::vec3& n) {
  const Sh3 y = sh3_basis(n);
  // sqrt(4 pi / (2l + 1)) per band.
  const float s0 = 3.5449077018110318f, s1 = 2.0466534158929770f, s2 = 1.5853309190424043f;
  Sh3 out;
  for (int i = 0; i < kSh3Count; ++i) {
    const int l = sh3_band(i);
    const float s = l == 0 ? s0 * zonal.x : (l == 1 ? s1 * zonal.y : s2 * zonal.z);
    out.c[i] = s * y.c[i];
  }
  return out;
}

Sh3 sh3_product(const Sh3& f, const Sh3& g) {
  Sh3 h;
  for (const ShTripleEntry& e : kTensor) h.c[e.k] += e.value * f.c[e.i] * g.c[e.j];
  return h;
}

Sh3Rgb sh3_product(const Sh3Rgb& f, const Sh3& g) {
  Sh3Rgb h;
  for (const ShTripleEntry& e : kTensor) h.c[e.k] += f.c[e.i] * (e.value * g.c[e.j]);
  return h;
}

Sh3 sh3_hemisphere_mask(const glm::vec3& n) {
  // Zonal step function about +z: (sqrt(pi), sqrt(3 pi) / 2, 0); its band 2 vanishes exactly.
  return sh3_rotate_zonal({1.7724538509055160f, 1.5349900619197327f, 0.0f}, n);
}

Sh3Rgb sh3_mask_hemisphere(const Sh3Rgb& f, const glm::vec3& n) {
  const Sh3 g = sh3_hemisphere_mask(n);
  Sh3Rgb h;
  for (const ShTripleEntry& e : kMaskTensor) h.c[e.k] += f.c[e.i] * (e.value * g.c[e.j]);
  return h;
}

}  // namespace overcast::codec
