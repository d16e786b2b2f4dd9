// Bake side of the occlusion record: frame from the most-occluded directions, NNLS face depths;
// and the box reading's fit (fit_occlusion_box).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <overcast/codec/nnls.hpp>
#include <overcast/codec/occlusion.hpp>
#include <overcast/codec/spherical_fibonacci.hpp>

namespace overcast::codec {
namespace {

using V3 = Eigen::Vector3d;

constexpr double kHalfPi = 1.57079632679489661923;
// Candidate rotations of the secondary axis tried around the principal-direction estimate.
constexpr int kRotationCandidates = 16;
// Budget of the local frame refinement (each evaluation is one 6x6 NNLS over all rays).
constexpr int kMaxRefineEvaluations = 96;

float sanitize_max(std::span<const float> distances, float max_distance) {
  if (std::isfinite(max_distance) && max_distance > 0.0f) return max_distance;
  float m = 0.0f;
  for (float d : distances)
    if (std::isfinite(d)) m = std::max(m, d);
  return m > 0.0f ? m : 1.0f;
}

double clean_distance(float d, float max_distance) {
  if (std::isnan(d)) return static_cast<double>(max_distance);
  return std::clamp(static_cast<double>(d), 0.0, static_cast<double>(max_distance));
}

bool clean_dir(const glm::vec3& d, double& x, double& y, double& z) {
  x = static_cast<double>(d.x), y = static_cast<double>(d.y), z = static_cast<double>(d.z);
  const double l = std::sqrt(x * x + y * y + z * z);
  if (!(l > 1e-12) || !std::isfinite(l)) return false;
  const double inv = 1.0 / l;
  x *= inv, y *= inv, z *= inv;
  return true;
}

V3 any_perpendicular(const V3& p) {
  const V3 a = std::abs(p.x()) < 0.9 ? V3(1, 0, 0) : V3(0, 1, 0);
  return (a - a.dot(p) * p).normalized();
}

V3 principal_axis(const Eigen::Matrix3d& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(m);
  return es.eigenvectors().col(2).normalized();  // eigenvalues ascending
}

struct Frame {
  V3 p = V3::UnitZ(), s = V3::UnitX(), t = V3::UnitY();
};

// The cleaned rays, computed once per fit instead of once per candidate frame (the sqrt and two
// divisions per ray used to dominate each evaluation). A fixed block on the stack keeps the fit
// allocation-free; probes with more valid rays than one block re-clean block by block on every
// pass, with the same per-ray arithmetic in the same order, so the result does not depend on
// the block size.
constexpr std::size_t kBlockRays = 512;
struct RayBlock {
  std::array<double, kBlockRays> x{}, y{}, z{};
  std::array<double, kBlockRays> d{};   // cleaned distance
  std::array<double, kBlockRays> w2{};  // squared row weight 1 / max(d, floor)^2
  std::array<double, kBlockRays> dw{};  // d w2
  std::size_t count = 0;
};

class Rays {
 public:
  Rays(std::span<const glm::vec3> dirs, std::span<const float> dist, float maxd)
      : dirs_(dirs), dist_(dist), maxd_(maxd), floor_d_(1e-3 * static_cast<double>(maxd)) {
    next_ = fill(0);
    whole_ = next_ >= dirs_.size();
  }

  // True when every valid ray is in the one block (block() is then all of them).
  bool whole() const { return whole_; }
  const RayBlock& block() const { return b_; }

  // Calls f(block, i) for every valid ray, in input order.
  template <class F>
  void each(F&& f) {
    if (whole_) {
      for (std::size_t i = 0; i < b_.count; ++i) f(b_, i);
      return;
    }
    for (std::size_t start = 0; start < dirs_.size();) {
      start = fill(start);
      for (std::size_t i = 0; i < b_.count; ++i) f(b_, i);
    }
  }

 private:
  std::size_t fill(std::size_t start) {
    b_.count = 0;
    std::size_t i = start;
    for (; i < dirs_.size() && b_.count < kBlockRays; ++i) {
      const std::size_t k = b_.count;
      if (!clean_dir(dirs_[i], b_.x[k], b_.y[k], b_.z[k])) continue;
      const double d = clean_distance(dist_[i], maxd_);
      const double rw = 1.0 / std::max(d, floor_d_);
      b_.d[k] = d;
      b_.w2[k] = rw * rw;
      b_.dw[k] = d * (rw * rw);
      ++b_.count;
    }
    return i;
  }

  std::span<const glm::vec3> dirs_;
  std::span<const float> dist_;
  float maxd_;
  double floor_d_;
  RayBlock b_;
  std::size_t next_ = 0;
  bool whole_ = false;
};

// The frame-independent part of the normal equations: b.b, the ridge and its prior.
struct Problem {
  double btb = 0.0, ridge = 0.0, prior = 0.0;
};

Problem make_problem(Rays& rays, float maxd) {
  double btb = 0.0, sum = 0.0, wsum = 0.0;
  rays.each([&](const RayBlock& b, std::size_t i) {
    btb += b.d[i] * b.dw[i];
    sum += b.dw[i];
    wsum += b.w2[i];
  });
  Problem pr;
  pr.prior = wsum > 0.0 ? sum / wsum : static_cast<double>(maxd);
  pr.ridge = 1e-6 * (wsum > 0.0 ? wsum : 1.0);
  pr.btb = btb + 6.0 * pr.ridge * pr.prior * pr.prior;
  return pr;
}

// Unconstrained solve of the (ridged, hence positive definite) 6x6 system by Cholesky. When every
// depth comes out positive this is the NNLS solution (all variables free, zero gradient), which
// is the common case; otherwise the caller falls back to the active-set solver.
bool solve_positive(const std::array<double, 36>& g, const std::array<double, 6>& atb,
                    std::array<double, 6>& x) {
  std::array<double, 36> l{};
  for (std::size_t j = 0; j < 6; ++j) {
    double s = g[j * 6 + j];
    for (std::size_t k = 0; k < j; ++k) s -= l[j * 6 + k] * l[j * 6 + k];
    if (!(s > 0.0)) return false;
    const double ljj = std::sqrt(s);
    l[j * 6 + j] = ljj;
    for (std::size_t i = j + 1; i < 6; ++i) {
      double v = g[i * 6 + j];
      for (std::size_t k = 0; k < j; ++k) v -= l[i * 6 + k] * l[j * 6 + k];
      l[i * 6 + j] = v / ljj;
    }
  }
  std::array<double, 6> y{};
  for (std::size_t i = 0; i < 6; ++i) {
    double v = atb[i];
    for (std::size_t k = 0; k < i; ++k) v -= l[i * 6 + k] * y[k];
    y[i] = v / l[i * 6 + i];
  }
  for (std::size_t ii = 6; ii-- > 0;) {
    double v = y[ii];
    for (std::size_t k = ii + 1; k < 6; ++k) v -= l[k * 6 + ii] * x[k];
    x[ii] = v / l[ii * 6 + ii];
    if (!(x[ii] > 0.0)) return false;
  }
  return true;
}

using Octants = std::array<std::array<double, 9>, 8>;

// The 6x6 system from the per-octant sums (pp, ss, tt, ps, pt, st products of the squared
// coordinates times the row weight, then the three A^T b terms), ridged, solved; returns the
// residual norm.
double solve_octants(const Octants& acc, const Problem& pr, std::array<double, 6>& x) {
  std::array<double, 36> g{};
  std::array<double, 6> atb{};
  for (std::size_t oct = 0; oct < 8; ++oct) {
    const std::array<double, 9>& a = acc[oct];
    const std::size_t ip = oct & 1u, is = 2 + ((oct >> 1) & 1u), it = 4 + ((oct >> 2) & 1u);
    g[ip * 6 + ip] += a[0];
    g[is * 6 + is] += a[1];
    g[it * 6 + it] += a[2];
    g[ip * 6 + is] += a[3];
    g[is * 6 + ip] += a[3];
    g[ip * 6 + it] += a[4];
    g[it * 6 + ip] += a[4];
    g[is * 6 + it] += a[5];
    g[it * 6 + is] += a[5];
    atb[ip] += a[6];
    atb[is] += a[7];
    atb[it] += a[8];
  }
  for (std::size_t k = 0; k < 6; ++k) {
    g[k * 6 + k] += pr.ridge;
    atb[k] += pr.ridge * pr.prior;
  }
  if (solve_positive(g, atb, x)) {
    double xg = 0.0, xb = 0.0;
    for (std::size_t i = 0; i < 6; ++i) {
      double row = 0.0;
      for (std::size_t j = 0; j < 6; ++j) row += g[i * 6 + j] * x[j];
      xg += x[i] * row;
      xb += x[i] * atb[i];
    }
    return std::sqrt(std::max(0.0, pr.btb - 2.0 * xb + xg));
  }
  const NnlsResult r = nnls_solve_normal(g, atb, pr.btb, 6, x);
  if (!r.converged) x.fill(pr.prior);
  return r.residual_norm;
}

// NNLS of the 6 depths for a frame; returns the residual norm. Rows are weighted by 1/distance,
// so the fit minimises relative error: the visibility test compares distances relative to the
// depth, and unweighted rows let the far rays of a room swamp the wall next to the probe
// (spec/records/occlusion.md has the measurement). A weak ridge term toward the mean distance
// keeps faces that no ray constrains (few rays) at a plausible depth instead of 0.
// One pass over the rays: a ray sees exactly one face per axis (the octant of its frame
// coordinates), so its row has 3 non-zeros and contributes 6 products to the Gram matrix and 3
// to A^T b, accumulated per octant without branches and scattered to the 6x6 system at the end.
// A ray's octant of the frame from the signs of its coordinates: bit 0 -p, bit 1 -s, bit 2 -t.
inline std::size_t octant_of(bool negative_p, double cs, double ct) {
  return static_cast<std::size_t>(negative_p) | (static_cast<std::size_t>(cs < 0.0) << 1) |
         (static_cast<std::size_t>(ct < 0.0) << 2);
}

// Adds a ray's terms to its octant's normal equations, all but the two (0 and 6) that depend on
// the primary coordinate alone: ws, wt are its squared s and t coordinates, w2 and dw its weights,
// pw its squared p coordinate times w2.
inline void add_secondary_terms(std::array<double, 9>& a, double ws, double wt, double w2, double dw, double pw) {
  const double sw = ws * w2;
  a[1] += sw * ws;
  a[2] += wt * wt * w2;
  a[3] += pw * ws;
  a[4] += pw * wt;
  a[5] += sw * wt;
  a[7] += ws * dw;
  a[8] += wt * dw;
}

double fit_depths(const Frame& f, Rays& rays, const Problem& pr, std::array<double, 6>& x) {
  Octants acc{};
  const double px = f.p.x(), py = f.p.y(), pz = f.p.z();
  const double sx = f.s.x(), sy = f.s.y(), sz = f.s.z();
  const double tx = f.t.x(), ty = f.t.y(), tz = f.t.z();
  rays.each([&](const RayBlock& b, std::size_t i) {
    const double ux = b.x[i], uy = b.y[i], uz = b.z[i];
    const double cp = ux * px + uy * py + uz * pz;
    const double cs = ux * sx + uy * sy + uz * sz;
    const double ct = ux * tx + uy * ty + uz * tz;
    const double wp = cp * cp, w2 = b.w2[i], dw = b.dw[i], pw = wp * w2;
    std::array<double, 9>& a = acc[octant_of(cp < 0.0, cs, ct)];
    a[0] += pw * wp;
    a[6] += wp * dw;
    add_secondary_terms(a, cs * cs, ct * ct, w2, dw, pw);
  });
  return solve_octants(acc, pr, x);
}

// The plain fit's search only turns the frame about a fixed primary, so each ray's primary
// coordinate, its +-p face and the +-p terms of the normal equations are fixed, and the
// secondary coordinates are a rotation of the ray's coordinates (x0, y0) in (s0, s90): per
// candidate angle, 4 products per ray instead of 9, and 7 sums instead of 9. Used when every
// valid ray fits one block (the baker's 128-512 rays); bigger probes take the general path.
class AngleRays {
 public:
  AngleRays(const RayBlock& b, const V3& p, const V3& s0, const V3& s90) : count_(b.count) {
    for (std::size_t i = 0; i < count_; ++i) {
      const double ux = b.x[i], uy = b.y[i], uz = b.z[i];
      const double cp = ux * p.x() + uy * p.y() + uz * p.z();
      x0_[i] = ux * s0.x() + uy * s0.y() + uz * s0.z();
      y0_[i] = ux * s90.x() + uy * s90.y() + uz * s90.z();
      const double wp = cp * cp;
      ip_[i] = static_cast<std::uint8_t>(cp < 0.0);
      pw_[i] = wp * b.w2[i];
      w2_[i] = b.w2[i];
      dw_[i] = b.dw[i];
      fixed_[ip_[i]][0] += pw_[i] * wp;
      fixed_[ip_[i]][1] += wp * b.dw[i];
    }
  }

  // Frame: s = cos(a) s0 + sin(a) s90, t = p x s = cos(a) s90 - sin(a) s0.
  double fit_depths(double a, const Problem& pr, std::array<double, 6>& x) const {
    Octants acc{};
    const double ca = std::cos(a), sa = std::sin(a);
    for (std::size_t i = 0; i < count_; ++i) {
      const double cs = ca * x0_[i] + sa * y0_[i];
      const double ct = ca * y0_[i] - sa * x0_[i];
      add_secondary_terms(acc[octant_of(ip_[i] != 0, cs, ct)], cs * cs, ct * ct, w2_[i], dw_[i], pw_[i]);
    }
    acc[0][0] = fixed_[0][0], acc[0][6] = fixed_[0][1];
    acc[1][0] = fixed_[1][0], acc[1][6] = fixed_[1][1];
    return solve_octants(acc, pr, x);
  }

 private:
  std::size_t count_;
  std::array<double, kBlockRays> x0_{}, y0_{}, pw_{}, w2_{}, dw_{};
  std::array<std::uint8_t, kBlockRays> ip_{};
  std::array<std::array<double, 2>, 2> fixed_{};
};

// The direction statistics of the primary: "most occluded" = nearest hits. Weights
// (d_min / d)^4 make the closest surface dominate (a plane at distance h contributes ~cos^4
// around its normal) without trusting a single ray. d_min is over every ray, valid direction or
// not (as documented).
struct Statistics {
  Eigen::Matrix3d m1 = Eigen::Matrix3d::Zero();
  V3 mean = V3::Zero();
};

Statistics direction_statistics(Rays& rays, std::span<const float> distances, float maxd) {
  double dmin = static_cast<double>(maxd);
  for (const float d : distances) dmin = std::min(dmin, clean_distance(d, maxd));
  dmin = std::max(dmin, 1e-4 * static_cast<double>(maxd));
  Statistics st;
  rays.each([&](const RayBlock& b, std::size_t i) {
    const V3 u(b.x[i], b.y[i], b.z[i]);
    const double r = dmin / std::max(dmin, b.d[i]);
    const double w = (r * r) * (r * r);
    st.m1 += w * u * u.transpose();
    st.mean += w * u;
  });
  return st;
}

// The box reading (OcclusionModel::kBox) for a fixed frame: each ray is assigned to the face it
// reaches first (min D_k / c_k over c_k > 0), then each face's depth is the weighted least
// squares solution of (D / (c d) - 1)^2 over its rays (relative error; closed form
// sum w a / sum w a^2 with a = 1 / (c d); w = kBoxOverWeight for a hit the box read too far in
// the previous pass, else 1); an escaped ray takes part only while the box would stop it short
// of max_distance. Initialised from the face of each ray's largest component. Returns the
// residual sum ((min_k D_k / c_k, capped at max_distance) - d)^2 / d^2 over every ray,
// unweighted: what the frame search compares.
constexpr int kBoxIterations = 12;
// Weight of a hit the box reads too far (reach > hit distance) against one it reads too near:
// the fit leans to reading surfaces nearer, where a box cannot describe them (a convex edge seen
// from outside). 16 took the free points 5 cm from a 5 cm wall from 0.012 to 0 of the sky
// (bench_visibility --points; 4 gave 0.0009).
constexpr double kBoxOverWeight = 16.0;
// The face of the box a ray reaches first and how far it goes: c = the ray's coordinates in the
// frame; face 2k + (c_k < 0) of the axis with the smallest depth / |c_k| (|c_k| > 1e-6), read as
// depth x (1 / |c_k|).
struct Reach {
  std::size_t face = 6;  // 6: none (not for a unit ray)
  double inv = 0.0;      // 1 / |c| of that axis
  double t = std::numeric_limits<double>::max();
};
// A ray seen from a frame: per axis the face it looks towards and 1 / |c_k| (0: the ray lies in
// that face's plane).
struct RayInFrame {
  std::array<std::uint8_t, 3> face{};
  std::array<double, 3> inv{};
};
inline RayInFrame in_frame(const Frame& f, const RayBlock& b, std::size_t i) {
  const double c[3] = {b.x[i] * f.p.x() + b.y[i] * f.p.y() + b.z[i] * f.p.z(),
                       b.x[i] * f.s.x() + b.y[i] * f.s.y() + b.z[i] * f.s.z(),
                       b.x[i] * f.t.x() + b.y[i] * f.t.y() + b.z[i] * f.t.z()};
  RayInFrame r;
  for (std::size_t k = 0; k < 3; ++k) {
    const double a = std::abs(c[k]);
    r.face[k] = static_cast<std::uint8_t>(2 * k + (c[k] < 0.0 ? 1 : 0));
    r.inv[k] = a > 1e-6 ? 1.0 / a : 0.0;
  }
  return r;
}
inline Reach reach_of(const RayInFrame& v, const std::array<double, 6>& depth) {
  Reach r;
  for (std::size_t k = 0; k < 3; ++k) {
    if (!(v.inv[k] > 0.0)) continue;
    const double t = depth[v.face[k]] * v.inv[k];
    if (t < r.t) r = {v.face[k], v.inv[k], t};
  }
  return r;
}

double fit_box_depths(const Frame& f, Rays& rays, double maxd, std::array<double, 6>& depth,
                      const std::array<double, 6>* start = nullptr) {
  const double floor_d = 1e-3 * maxd, lo = 1e-4 * maxd;
  // The rays' view from the frame, computed once when they are all in one block (the baker's
  // 256), else per pass: the same numbers either way.
  std::array<RayInFrame, kBlockRays> seen;
  const bool cached = rays.whole();
  if (cached) {
    const RayBlock& b = rays.block();
    for (std::size_t i = 0; i < b.count; ++i) seen[i] = in_frame(f, b, i);
  }
  const auto reach = [&](const RayBlock& b, std::size_t i) {
    return reach_of(cached ? seen[i] : in_frame(f, b, i), depth);
  };
  std::array<double, 6> sa{}, saa{};
  if (start != nullptr) {
    depth = *start;  // a frame turned a little from the one these depths fit: the assignment is nearly right
  } else {
    // Start: every face at 1, so each hit goes to the axis of its largest component.
    depth.fill(1.0);
    rays.each([&](const RayBlock& b, std::size_t i) {
      if (b.d[i] >= maxd) return;
      const Reach r = reach(b, i);
      if (r.face == 6) return;
      const double a = r.inv / std::max(b.d[i], floor_d);
      sa[r.face] += a, saa[r.face] += a * a;
    });
    for (std::size_t k = 0; k < 6; ++k) depth[k] = saa[k] > 0.0 ? std::clamp(sa[k] / saa[k], lo, maxd) : maxd;
  }
  for (int it = 0; it < kBoxIterations; ++it) {
    sa.fill(0.0), saa.fill(0.0);
    rays.each([&](const RayBlock& b, std::size_t i) {
      const Reach r = reach(b, i);
      if (r.face == 6 || (b.d[i] >= maxd && r.t >= maxd)) return;
      const double a = r.inv / std::max(b.d[i], floor_d);
      const double w = (b.d[i] < maxd && r.t > b.d[i]) ? kBoxOverWeight : 1.0;
      sa[r.face] += w * a, saa[r.face] += w * (a * a);
    });
    bool moved = false;
    for (std::size_t k = 0; k < 6; ++k) {
      if (!(saa[k] > 0.0)) continue;
      const double next = std::clamp(sa[k] / saa[k], lo, maxd);
      moved = moved || std::abs(next - depth[k]) > 1e-9 * depth[k];
      depth[k] = next;
    }
    if (!moved) break;  // the assignment no longer changes
  }
  double res = 0.0;
  rays.each([&](const RayBlock& b, std::size_t i) {
    const double t = std::min(maxd, reach(b, i).t);
    const double e = (t - b.d[i]) / std::max(b.d[i], floor_d);
    res += e * e;
  });
  return res;
}

// The frame of primary p whose secondary is turned by angle a from s0 towards s90 (= p x s0).
Frame frame_about(const V3& p, const V3& s0, const V3& s90, double a) {
  Frame c;
  c.p = p;
  c.s = std::cos(a) * s0 + std::sin(a) * s90;
  c.t = c.p.cross(c.s);
  return c;
}

// Frame turned by `angle` about one of its own axes (0: p, 1: s, 2: t), re-orthonormalised.
Frame turned(const Frame& f, int axis, double angle) {
  const V3 about = axis == 0 ? f.p : (axis == 1 ? f.s : f.t);
  const Eigen::AngleAxisd r(angle, about);
  Frame c;
  c.p = (r * f.p).normalized();
  c.s = r * f.s;
  c.s = (c.s - c.s.dot(c.p) * c.p).normalized();
  c.t = c.p.cross(c.s);
  return c;
}

// Local search with a shrinking step (from `step` down to `min_step`) over turns of the whole
// frame about its own axes, the lowest residual kept; at most `budget` evaluations in all.
// eval(frame, depths) fits the depths of a frame and returns its residual.
template <class Eval>
void turn_search(Frame& best_f, std::array<double, 6>& best_x, double& best, double step, double min_step,
                 int& evaluations, int budget, Eval&& eval) {
  std::array<double, 6> x{};
  while (step > min_step && evaluations < budget && best > 0.0) {  // a residual of 0 cannot improve
    bool improved = false;
    for (int axis = 0; axis < 3 && !improved; ++axis) {
      for (const double sign : {1.0, -1.0}) {
        const Frame c = turned(best_f, axis, sign * step);
        ++evaluations;
        const double res = eval(c, x);
        if (res < best * (1.0 - 1e-9)) {
          best = res, best_x = x, best_f = c;
          improved = true;
          break;
        }
      }
    }
    if (!improved) step *= 0.5;
  }
}

void write_fit(OcclusionFit& fit, const Frame& f, const std::array<double, 6>& x, double maxd) {
  for (int k = 0; k < 3; ++k) {
    fit.primary[static_cast<std::size_t>(k)] = static_cast<float>(f.p[k]);
    fit.secondary[static_cast<std::size_t>(k)] = static_cast<float>(f.s[k]);
  }
  for (std::size_t k = 0; k < 6; ++k) fit.depth[k] = static_cast<float>(std::clamp(x[k], 0.0, maxd));
}

constexpr int kBoxSearchEvaluations = 60;
constexpr int kBoxRotations = 4;
// The frames are searched on every k-th ray, k = max(1, rays / kBoxSearchRays), and the best
// frame's depths are then fitted on all of them: 4.2x faster at 256 rays, with the same mean
// relative error on the bench's probes (0.0288; 32 rays would give 0.0289, 16 rays 0.039).
constexpr std::size_t kBoxSearchRays = 64;

OcclusionFit fit_box_impl(std::span<const glm::vec3> dirs, std::span<const float> distances, float max_distance) {
  const std::size_t n = std::min(dirs.size(), distances.size());
  dirs = dirs.first(n);
  distances = distances.first(n);
  const float maxd = sanitize_max(distances, max_distance);
  OcclusionFit fit;
  fit.depth.fill(maxd);
  if (n < 6) return fit;
  Rays all(dirs, distances, maxd);
  const Statistics st = direction_statistics(all, distances, maxd);
  const std::size_t stride = std::max<std::size_t>(1, n / kBoxSearchRays);
  std::vector<glm::vec3> search_dirs;
  std::vector<float> search_distances;
  if (stride > 1) {
    search_dirs.reserve(n / stride + 1);
    search_distances.reserve(n / stride + 1);
    for (std::size_t i = 0; i < n; i += stride) {
      search_dirs.push_back(dirs[i]);
      search_distances.push_back(distances[i]);
    }
  }
  Rays searched(search_dirs, search_distances, maxd);
  Rays& rays = stride > 1 ? searched : all;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(st.m1);
  const double md = static_cast<double>(maxd);
  double best = std::numeric_limits<double>::max();
  Frame best_f;
  std::array<double, 6> best_x{}, x{};
  best_x.fill(md);
  for (int e = 2; e >= 0; --e) {  // the most occluded axis first: ties keep it
    V3 p = es.eigenvectors().col(e);
    if (!p.allFinite() || p.norm() < 0.5) continue;
    p.normalize();
    if (st.mean.dot(p) < 0.0) p = -p;
    const V3 s0 = any_perpendicular(p), s90 = p.cross(s0);
    for (int k = 0; k < kBoxRotations; ++k) {
      const Frame c = frame_about(p, s0, s90, kHalfPi * k / kBoxRotations);
      const double r = fit_box_depths(c, rays, md, x);
      if (r < best) best = r, best_f = c, best_x = x;
    }
  }
  int evaluations = 0;
  // Each turned frame starts from the best frame's depths (fewer alternations to converge).
  turn_search(best_f, best_x, best, 0.25, 2e-3, evaluations, kBoxSearchEvaluations,
              [&](const Frame& c, std::array<double, 6>& out) { return fit_box_depths(c, rays, md, out, &best_x); });
  if (stride > 1) {  // the chosen frame's depths from every ray, starting from the searched ones
    const std::array<double, 6> searched_x = best_x;
    fit_box_depths(best_f, all, md, best_x, &searched_x);
  }
  write_fit(fit, best_f, best_x, md);
  return fit;
}

OcclusionFit fit_impl(std::span<const glm::vec3> dirs, std::span<const float> distances,
                      float max_distance, bool refine) {
  const std::size_t n = std::min(dirs.size(), distances.size());
  dirs = dirs.first(n);
  distances = distances.first(n);
  const float maxd = sanitize_max(distances, max_distance);
  OcclusionFit fit;
  fit.depth.fill(maxd);
  if (n < 6) return fit;

  Rays rays(dirs, distances, maxd);
  const Problem pr = make_problem(rays, maxd);
  const Statistics st = direction_statistics(rays, distances, maxd);
  Frame f;
  f.p = principal_axis(st.m1);
  if (!f.p.allFinite() || f.p.norm() < 0.5) f.p = V3(0, 0, 1);
  if (st.mean.dot(f.p) < 0.0) f.p = -f.p;  // primary points at the nearest occluder

  // Secondary: the same statistics over the rays outside the primary's two 45-degree cones
  // (those belong to the +-p faces), re-normalised to their own nearest hit and projected off
  // the primary.
  double dmin2 = static_cast<double>(maxd);
  const double cone = std::sqrt(0.5);
  rays.each([&](const RayBlock& b, std::size_t i) {
    const V3 u(b.x[i], b.y[i], b.z[i]);
    if (std::abs(u.dot(f.p)) < cone) dmin2 = std::min(dmin2, b.d[i]);
  });
  dmin2 = std::max(dmin2, 1e-4 * static_cast<double>(maxd));
  Eigen::Matrix3d m2 = Eigen::Matrix3d::Zero();
  rays.each([&](const RayBlock& b, std::size_t i) {
    const V3 u(b.x[i], b.y[i], b.z[i]);
    const double c = u.dot(f.p);
    if (std::abs(c) >= cone) return;
    const double r = dmin2 / std::max(dmin2, b.d[i]);
    const V3 up = u - c * f.p;
    m2 += ((r * r) * (r * r)) * up * up.transpose();
  });
  V3 s0 = principal_axis(m2);
  s0 = s0 - s0.dot(f.p) * f.p;
  s0 = (s0.allFinite() && s0.norm() > 1e-6) ? V3(s0.normalized()) : any_perpendicular(f.p);
  const V3 s90 = f.p.cross(s0);

  // The projected statistics are a weak cue for the secondary (grazing hits on the primary's
  // wall spread in every direction), so the rotation about the primary is chosen by the fit
  // itself: the cube is symmetric under quarter turns, so [0, 90 deg) covers every secondary;
  // a sweep, then a local search on the angle alone, keeps the lowest residual.
  // Both the sweep and the plain fit's local search are parametrised by the angle a about the
  // primary (frame s = cos(a) s0 + sin(a) s90); the refined fit's search then turns the frame.
  const auto frame_at = [&](double a) { return frame_about(f.p, s0, s90, a); };
  std::optional<AngleRays> fast;
  if (rays.whole()) fast.emplace(rays.block(), f.p, s0, s90);
  const auto eval_angle = [&](double a, std::array<double, 6>& out) {
    return fast ? fast->fit_depths(a, pr, out) : fit_depths(frame_at(a), rays, pr, out);
  };
  std::array<double, 6> best_x{}, x{};
  double best_a = 0.0;
  double best = eval_angle(0.0, best_x);
  for (int k = 1; k < kRotationCandidates; ++k) {
    const double a = kHalfPi * k / kRotationCandidates;
    const double r = eval_angle(a, x);
    if (r < best) best = r, best_x = x, best_a = a;
  }
  double step = kHalfPi / kRotationCandidates / 2.0;
  int evaluations = 0;
  if (!refine) {
    while (step > 1e-3 && evaluations < kMaxRefineEvaluations) {
      bool improved = false;
      for (const double sign : {1.0, -1.0}) {
        ++evaluations;
        const double a = best_a + sign * step;
        const double res = eval_angle(a, x);
        if (res < best * (1.0 - 1e-9)) {
          best = res, best_x = x, best_a = a;
          improved = true;
          break;
        }
      }
      if (!improved) step *= 0.5;
    }
  }
  Frame best_f = frame_at(best_a);

  // Local search with a shrinking step: on the angle about the primary only (fit_occlusion,
  // above), or on the whole frame, tilts of the primary included (fit_occlusion_refined).
  // Bounded, so the fit stays a fixed cost per probe.
  if (refine) {
    turn_search(best_f, best_x, best, step, 1e-3, evaluations, kMaxRefineEvaluations,
                [&](const Frame& c, std::array<double, 6>& out) { return fit_depths(c, rays, pr, out); });
  }
  write_fit(fit, best_f, best_x, static_cast<double>(maxd));
  return fit;
}

}  // namespace

OcclusionFit fit_occlusion(std::span<const glm::vec3> dirs, std::span<const float> distances,
                           float max_distance) {
  return fit_impl(dirs, distances, max_distance, false);
}

OcclusionFit fit_occlusion_box(std::span<const glm::vec3> dirs, std::span<const float> distances,
                               float max_distance) {
  return fit_box_impl(dirs, distances, max_distance);
}

OcclusionFit fit_occlusion_refined(std::span<const glm::vec3> dirs,
                                   std::span<const float> distances, float max_distance) {
  return fit_impl(dirs, distances, max_distance, true);
}

OcclusionFit fit_occlusion_for(std::span<const glm::vec3> dirs, std::span<const float> distances, float max_distance,
                               OcclusionModel model) {
  return model == OcclusionModel::kBox ? fit_box_impl(dirs, distances, max_distance)
                                       : fit_impl(dirs, distances, max_distance, false);
}

OcclusionFit occlusion_as_blend(const OcclusionFit& box, float max_distance) {
  std::array<glm::vec3, kOcclusionFoldDirections> dirs{};
  std::array<float, kOcclusionFoldDirections> distances{};
  for (std::uint32_t i = 0; i < kOcclusionFoldDirections; ++i) {
    dirs[i] = sf_direction(i, kOcclusionFoldDirections);
    const float d = occlusion_depth(box, dirs[i], OcclusionModel::kBox);
    // (fit_occlusion's own rules take a bad max_distance; only a usable one clamps here)
    distances[i] = max_distance > 0.0f && std::isfinite(max_distance) ? std::min(d, max_distance) : d;
  }
  return fit_occlusion(dirs, distances, max_distance);
}

}  // namespace overcast::codec
