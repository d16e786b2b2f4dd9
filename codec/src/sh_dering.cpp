// Exact SH3 minimum over the sphere and bake-time deringing by adaptive sinc^4 windowing
// (Sloan 2017; spec/lighting.md, section 7): the window is the weakest that makes the
// *irradiance* of the windowed radiance non-negative, since the irradiance is what is shaded.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include <overcast/codec/sh_ops.hpp>

namespace overcast::codec {
namespace {

struct Quadric {  // c + b.x + x^T Q x, equal to the SH3 function on the unit sphere
  double c = 0.0;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
};

Quadric to_quadric(const Sh3& f) {
  constexpr double k0 = 0.28209479177387814, k1 = 0.48860251190291992, k2 = 1.0925484305920792,
                   k3 = 0.31539156525252005, k4 = 0.54627421529603959;
  double c[kSh3Count];
  for (int i = 0; i < kSh3Count; ++i) c[i] = static_cast<double>(f.c[i]);
  Quadric p;
  p.c = k0 * c[0];
  p.b = Eigen::Vector3d(-k1 * c[3], -k1 * c[1], k1 * c[2]);
  // Y_20 = k3 (3 z^2 - 1) = k3 (2 z^2 - x^2 - y^2) on the sphere, which keeps Q homogeneous.
  const double xx = -k3 * c[6] + k4 * c[8], yy = -k3 * c[6] - k4 * c[8], zz = 2.0 * k3 * c[6];
  const double xy = 0.5 * k2 * c[4], yz = -0.5 * k2 * c[5], xz = -0.5 * k2 * c[7];
  p.q << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return p;
}


// The quadric in Q's eigenbasis. A window scales b by h_1 and Q by h_2, which leaves the
// eigenvectors alone, so the deringing search decomposes each channel once.
struct EigenQuadric {
  double c = 0.0;
  Eigen::Vector3d lam = Eigen::Vector3d::Zero();   // ascending
  Eigen::Vector3d beta = Eigen::Vector3d::Zero();  // b in the eigenbasis
  Eigen::Matrix3d v = Eigen::Matrix3d::Identity();
};

EigenQuadric decompose(const Sh3& f) {
  const Quadric p = to_quadric(f);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(p.q);
  EigenQuadric e;
  e.c = p.c;
  e.lam = eig.eigenvalues();
  e.v = eig.eigenvectors();
  e.beta = e.v.transpose() * p.b;
  return e;
}

// Minimum of c + sum lam_i u_i^2 + beta_i u_i over |u| = 1; returns the value, u in `u_out`.
double eigen_minimum(double c, const Eigen::Vector3d& lam, const Eigen::Vector3d& beta, Eigen::Vector3d* u_out) {
  const double bnorm = beta.norm();
  const double scale = std::max({bnorm, std::abs(lam[0]), std::abs(lam[2]), 1e-300});
  auto value = [&](const Eigen::Vector3d& u) { return c + u.dot(lam.cwiseProduct(u)) + beta.dot(u); };
  // The global minimizer satisfies u_i = -beta_i / (2 (lam_i - mu)) with mu <= lam_0, where
  // |u(mu)| is monotone on (-inf, lam_0): bracket [lam_0 - |beta| / 2, lam_0) and bisect.
  auto u_of = [&](double mu) {
    Eigen::Vector3d u;
    for (int i = 0; i < 3; ++i) {
      const double den = 2.0 * (lam[i] - mu);
      u[i] = den > 0.0 ? -beta[i] / den : 0.0;
    }
    return u;
  };
  Eigen::Vector3d best_u(0.0, 0.0, 1.0);
  double best = value(best_u);
  auto consider = [&](const Eigen::Vector3d& u) {
    const double n = u.norm();
    if (!(n > 0.0) || !std::isfinite(n)) return;
    const Eigen::Vector3d un = u / n;
    const double val = value(un);
    if (val < best) {
      best = val;
      best_u = un;
    }
  };
  for (int i = 0; i < 3; ++i) {  // the eigen-directions: exact when b = 0
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[i] = 1.0;
    consider(e);
    consider(-e);
  }
  if (bnorm > 0.0) {
    // Safeguarded Newton on g(mu) = 1 / |u(mu)| - 1, which is nearly linear in mu (More and
    // Sorensen), falling back to bisection whenever a step leaves the bracket.
    double lo = lam[0] - 0.5 * bnorm - 1e-12 * scale, hi = lam[0];
    double mu = lo;
    for (int it = 0; it < 100 && hi - lo > 1e-15 * scale; ++it) {
      const Eigen::Vector3d u = u_of(mu);
      const double n = u.norm();
      if (!(n > 0.0)) {
        lo = mu;
        mu = 0.5 * (lo + hi);
        continue;
      }
      const double g = 1.0 / n - 1.0;
      if (g > 0.0) lo = mu;
      else hi = mu;
      if (std::abs(g) < 1e-15) break;
      double dn = 0.0;  // d|u|/dmu = sum u_i^2 / (lam_i - mu) / |u|
      for (int i = 0; i < 3; ++i)
        if (lam[i] - mu > 0.0) dn += u[i] * u[i] / (lam[i] - mu);
      dn /= n;
      const double step = dn > 0.0 ? g / (dn / (n * n)) : 0.0;  // g' = -dn / |u|^2
      double next = mu + step;
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      mu = next;
    }
    lo = mu;
    consider(u_of(lo));
    // Hard case: beta has (almost) no component along the lowest eigenvectors, so |u| < 1 at
    // mu = lam_0 and the remainder of the unit length goes along them.
    const double gap = 1e-9 * scale;
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    int free_axis = 0;
    for (int i = 0; i < 3; ++i) {
      if (lam[i] - lam[0] > gap) u[i] = -beta[i] / (2.0 * (lam[i] - lam[0]));
      else free_axis = i;
    }
    const double rest = 1.0 - u.squaredNorm();
    if (rest >= 0.0) {
      for (int axis = 0; axis <= free_axis; ++axis) {
        for (double sign : {1.0, -1.0}) {
          Eigen::Vector3d w = u;
          w[axis] = sign * std::sqrt(rest);
          consider(w);
        }
      }
    }
  }
  if (u_out) *u_out = best_u;
  return best;
}

bool finite(const Sh3& f) {
  for (float v : f.c)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

float sh3_minimum(const Sh3& f, glm::vec3* where) {
  if (!finite(f)) {
    if (where) *where = glm::vec3(0.0f, 1.0f, 0.0f);
    return std::numeric_limits<float>::quiet_NaN();
  }
  const EigenQuadric e = decompose(f);
  Eigen::Vector3d u;
  const double m = eigen_minimum(e.c, e.lam, e.beta, &u);
  if (where) {
    const Eigen::Vector3d x = e.v * u;
    *where = glm::vec3(static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2]));
  }
  return static_cast<float>(m);
}

glm::vec2 sh3_sinc4_window(float width) {
  auto h = [width](int l) {
    const double x = 3.14159265358979323846 * l / static_cast<double>(width);
    const double s = x == 0.0 ? 1.0 : std::sin(x) / x;
    return static_cast<float>(s * s * s * s);
  };
  return {h(1), h(2)};
}

Sh3 sh3_apply_window(const Sh3& f, const glm::vec2& window) {
  Sh3 out = f;
  for (int i = 1; i < 4; ++i) out.c[i] *= window.x;
  for (int i = 4; i < kSh3Count; ++i) out.c[i] *= window.y;
  return out;
}

Sh3Rgb sh3_apply_window(const Sh3Rgb& f, const glm::vec2& window) {
  Sh3Rgb out = f;
  for (int i = 1; i < 4; ++i) out.c[i] *= window.x;
  for (int i = 4; i < kSh3Count; ++i) out.c[i] *= window.y;
  return out;
}

namespace {

// The search runs over t = 2 / w in [0, 1]: t = 0 is no window, t = 1 the strongest sinc^4
// window before its band-2 factor would rise again (w < 2).
glm::vec2 window_at(double t) {
  return t <= 0.0 ? glm::vec2(1.0f) : sh3_sinc4_window(static_cast<float>(2.0 / t));
}

// `channels` are radiance SH3. A window h_l and the cosine convolution A_l are both band-wise
// scalings, so they commute: the irradiance of the windowed radiance is the windowed
// irradiance, and each channel's irradiance quadric is decomposed once.
glm::vec2 find_window(const Sh3* channels, int count) {
  EigenQuadric eq[3];
  double tol[3];
  for (int ch = 0; ch < count; ++ch) {
    if (!finite(channels[ch])) return glm::vec2(0.0f);
    eq[ch] = decompose(sh3_convolve_cosine(channels[ch]));
    // Tolerance relative to the channel's mean irradiance, so the test is scale-free.
    tol[ch] = 1e-6 * std::abs(eq[ch].c) + 1e-30;
  }
  auto feasible = [&](const glm::vec2& h) {
    for (int ch = 0; ch < count; ++ch) {
      const double m = eigen_minimum(eq[ch].c, eq[ch].lam * static_cast<double>(h.y),
                                     eq[ch].beta * static_cast<double>(h.x), nullptr);
      if (!(m >= -tol[ch])) return false;
    }
    return true;
  };
  if (feasible(glm::vec2(1.0f))) return glm::vec2(1.0f);
  // The minimum is not monotonic in w (a stronger window can ring more), so bisection alone
  // could stop at a later crossing: scan t densely for the first feasible width, then bisect
  // inside that one bracket.
  constexpr int kSteps = 64;
  for (int k = 1; k <= kSteps; ++k) {
    const double t = static_cast<double>(k) / kSteps;
    if (!feasible(window_at(t))) continue;
    double lo = static_cast<double>(k - 1) / kSteps, hi = t;
    for (int it = 0; it < 32; ++it) {
      const double mid = 0.5 * (lo + hi);
      (feasible(window_at(mid)) ? hi : lo) = mid;
    }
    return window_at(hi);
  }
  return glm::vec2(0.0f);
}

}  // namespace

Sh3 sh3_dering(const Sh3& f, glm::vec2* window_out) {
  const Sh3 channels[1] = {f};
  const glm::vec2 h = find_window(channels, 1);
  if (window_out) *window_out = h;
  return h == glm::vec2(1.0f) ? f : sh3_apply_window(f, h);
}

Sh3Rgb sh3_dering(const Sh3Rgb& radiance, glm::vec2* window_out) {
  Sh3 channels[3];
  for (int i = 0; i < kSh3Count; ++i) {
    channels[0].c[i] = radiance.c[i].x;
    channels[1].c[i] = radiance.c[i].y;
    channels[2].c[i] = radiance.c[i].z;
  }
  const glm::vec2 h = find_window(channels, 3);
  if (window_out) *window_out = h;
  return h == glm::vec2(1.0f) ? radiance : sh3_apply_window(radiance, h);
}

}  // namespace overcast::codec
