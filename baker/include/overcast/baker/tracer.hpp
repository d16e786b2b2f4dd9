// The baker's Monte Carlo path tracer over an Embree BVH. Used by bake(); public so that tests
// and benchmarks can measure radiance and ray throughput without writing a container.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include <glm/vec3.hpp>

#include <overcast/baker/scene.hpp>
#include <overcast/baker/sky.hpp>
#include <overcast/codec/sh.hpp>
#include <overcast/baker/result.hpp>

namespace overcast::baker {

/// Paths follow their first kCertainBounces bounces for certain; beyond them, up to the caller's
/// `bounces`, each bounce survives with probability min(kRouletteSurvivalMax, the largest albedo
/// channel there) and carries 1 / that probability (Russian roulette, spec/lighting.md 12.2).
/// `bounces` <= kCertainBounces traces exactly what it did before roulette existed.
inline constexpr std::uint32_t kCertainBounces = 3;
inline constexpr float kRouletteSurvivalMax = 0.95f;
/// The bake's and the reference's default `bounces`: deep enough that what roulette leaves out
/// is negligible for albedos up to about 0.8 (0.8^17 = 2% of the light a path can carry).
inline constexpr std::uint32_t kDefaultBounces = 16;

/// Closest hit of one ray.
struct RayHit {
  bool hit = false;
  float t = 0.0f;              ///< metres along the unit direction
  bool back_face = false;      ///< the ray met the triangle's back (clockwise) side
  std::uint32_t mesh = 0;      ///< index into Scene::meshes
  std::uint32_t triangle = 0;  ///< triangle index within the mesh
  float u = 0.0f, v = 0.0f;    ///< barycentrics of vertices 1 and 2
};

/// Running sums for the Monte Carlo noise of a probe's irradiance: per axis direction k (+x, -x,
/// +y, -y, +z, -z), the samples x_i = 4 pi luminance(L_i) max(0, d_i . a_k) of the primary rays.
struct ProbeNoise {
  double count = 0.0;
  double sum[6] = {0, 0, 0, 0, 0, 0};
  double sum_squares[6] = {0, 0, 0, 0, 0, 0};
  void merge(const ProbeNoise& o);
  /// Largest relative standard error over the six axes of the mean of x (an estimate of the
  /// irradiance facing that axis): sqrt(var(x) / count) / (mean(x) + floor_fraction x the
  /// brightest axis' mean). Conservative for stratified rays. 0 for a black probe.
  double relative_error(double floor_fraction = 0.1) const;
};

/// What one probe's rays saw.
struct ProbeTrace {
  codec::Sh3Rgb radiance;           ///< Monte Carlo SH3 projection of incoming radiance
  float back_face_fraction = 0.0f;  ///< of the primary rays that hit something
  float hit_fraction = 0.0f;        ///< primary rays that hit geometry / all primary rays
  float nearest_back_face = 0.0f;   ///< distance of the closest back-face hit (0 if none)
  glm::vec3 nearest_back_face_dir{0.0f};
  glm::vec3 nearest_back_face_normal{0.0f};  ///< that face's front normal (unit; 0 if none)
  /// The nearest front face seen, by distance to the plane of its hit (t |dir . normal|, a ray
  /// that grazes a near wall still measures it): 0 and a zero normal if no front face was hit.
  float nearest_front_plane = 0.0f;
  glm::vec3 nearest_front_normal{0.0f};
  std::uint64_t rays = 0;           ///< every ray cast, bounces included
  ProbeNoise noise;                 ///< of the primary rays' radiance
};

/// The scene's punctual lights at a surface point, computed analytically (lighting.md 12.2).
struct DirectLight {
  codec::Sh3Rgb sh;             ///< sum of E_k Y(w_k) over the visible lights in the hemisphere
  glm::vec3 irradiance{0.0f};   ///< exact: sum of E_k max(0, n . w_k) over the visible lights
};

/// One ray as the tracer hands it to Embree (rtcIntersect1 / rtcIntersect1M, closest hit): what
/// a RayRecorder sees.
struct TracedRay {
  glm::vec3 origin{0.0f};
  glm::vec3 dir{0.0f};  ///< unit
  float tnear = 0.0f;
  float tfar = 0.0f;    ///< metres; +infinity for an unbounded ray
};

/// Sees every ray a Tracer casts, for benchmarks that replay them through plain Embree
/// (bench/bench_trace.cpp). record() runs on the thread that casts the rays, in the order that
/// thread casts them, and on several threads at once in a parallel bake: the recorder does its
/// own locking. bake() calls begin_phase() on its own thread before each phase's workers start
/// (names as in PhaseReport). With no recorder set the tracer pays one null test per batch.
class RayRecorder {
 public:
  virtual ~RayRecorder() = default;
  virtual void begin_phase(std::string_view name) = 0;
  virtual void record(std::span<const TracedRay> rays) = 0;
};

/// Deterministic random stream id for item `index` of a phase, from the bake seed.
std::uint64_t stream_id(std::uint64_t seed, std::uint32_t phase, std::uint64_t index);

/// The bounce cache (spec/lighting.md 12.5): irradiance gathered once at points spread over the
/// scene's opaque front faces, grouped into cells of `cell` metres by the dominant axis of
/// their normal. A primary ray (trace_probe, trace_surface) whose first hit is the front face of
/// an opaque mesh, in a cell that has an entry whose representative point it can see, takes
/// that entry's irradiance there (albedo / pi x E, plus the punctual lights' exact part)
/// instead of following its own path on: the paths of many points, shared by every ray that
/// lands in the cell, at the cost of one visibility ray.
struct BounceCacheSettings {
  float cell = 0.25f;             ///< metres; > 0
  float samples_per_cell = 4.0f;  ///< expected points per cell x cell of surface area; > 0
  std::uint32_t paths = 128;      ///< per entry, shared among its points (at least one each)
  /// The `bounces` of the rays that will read it: its points' paths take one less.
  std::uint32_t bounces = kDefaultBounces;
  std::uint64_t seed = 1;
  /// The most points: a larger cell is used where the scene's area needs more.
  std::uint64_t max_points = std::uint64_t{1} << 21;
};

/// What plan_bounce_cache() chose.
struct BounceCachePlan {
  float cell = 0.0f;             ///< metres, after max_points
  std::uint64_t points = 0;
  std::size_t entries = 0;
  std::uint64_t bytes = 0;       ///< the points and entries while it is built
};

class Tracer {
 public:
  /// Builds the BVH. The scene must outlive the tracer (it keeps a reference); the sky is copied.
  /// `sources` says what emits: the sky (escaped paths), the scene's lights (punctual lights by
  /// next-event estimation with shadow rays at every path vertex and analytically at the point
  /// traced from; emissive surfaces when a path hits their front face), or both (kAuto: both).
  /// Fails (kInvalidArgument / kIo) when Embree cannot build the scene or a light is invalid.
  /// `sample_sky` false: an environment sky gets no light samples (benchmarks' "before").
  static Result<Tracer> create(const Scene& scene, const Sky& sky, LightSources sources = LightSources::kBoth,
                               bool sample_sky = true);

  Tracer(Tracer&&) noexcept;
  Tracer& operator=(Tracer&&) noexcept;
  ~Tracer();

  RayHit intersect(const glm::vec3& origin, const glm::vec3& dir, float tmax) const;

  /// Closest hits of rays from one origin: hits[i] along dirs[i] (unit), bounded by tmax;
  /// hits.size() >= dirs.size(). Cast as one Embree stream: the same hits as intersect() ray by
  /// ray, at less cost per ray. Thread-safe.
  void intersect_from(const glm::vec3& origin, std::span<const glm::vec3> dirs, float tmax, std::span<RayHit> hits) const;

  /// Hands every ray cast from now on to `recorder` (nullptr: none). Not thread-safe: set it
  /// before tracing; the recorder must outlive the tracing.
  void set_ray_recorder(RayRecorder* recorder);

  /// Incoming radiance at p over the whole sphere: `rays` stratified uniform directions (a
  /// spherical Fibonacci set randomly rotated per stream), each path followed for up to
  /// `bounces` Lambertian bounces; escaped paths take the sky's radiance. Punctual lights
  /// visible from p are added analytically, E_k Y(w_k) (not sampled by the rays). Emissive
  /// surfaces also get one light sample per ray and one at every bounce, weighted against the
  /// rays by multiple importance sampling (spec/lighting.md 12.2). Thread-safe.
  ProbeTrace trace_probe(const glm::vec3& p, std::uint32_t rays, std::uint32_t bounces,
                         std::uint64_t stream) const;

  /// Incoming radiance above a surface point with unit normal n (the lower hemisphere is zero
  /// in the result): `rays` stratified directions over the upper hemisphere from p + offset n.
  /// With `noise`, its axis 0 (+x slot) gathers x_i = 2 pi luminance(L_i) max(0, d_i . n): an
  /// estimate of the irradiance at n, for ProbeNoise::relative_error (the other axes stay 0).
  /// The punctual lights above the surface are added analytically (DirectLight::sh); with
  /// `direct`, that part is also returned on its own with its exact irradiance at n.
  codec::Sh3Rgb trace_surface(const glm::vec3& p, const glm::vec3& n, std::uint32_t rays,
                              std::uint32_t bounces, std::uint64_t stream,
                              std::uint64_t* rays_cast = nullptr, ProbeNoise* noise = nullptr,
                              DirectLight* direct = nullptr) const;

  /// The punctual lights' part at a surface point (p + offset n), shadowed; the shadow rays are
  /// added to rays_cast.
  DirectLight direct_light(const glm::vec3& p, const glm::vec3& n, std::uint64_t* rays_cast = nullptr) const;

  /// Irradiance at surface point p with unit normal n (the normal's side): `paths` cosine-weighted
  /// directions from p + offset n (a randomly shifted Fibonacci lattice over the unit square),
  /// each followed for up to `bounces` Lambertian bounces; E = pi x mean radiance, plus the
  /// punctual lights' exact irradiance at p (next-event estimation). Thread-safe.
  glm::vec3 irradiance(const glm::vec3& p, const glm::vec3& n, std::uint32_t paths, std::uint32_t bounces,
                       std::uint64_t stream, std::uint64_t* rays_cast = nullptr) const;

  /// Turns the bounce cache on: places its points on the surfaces and groups them into entries.
  /// An entry is gathered when a primary ray first reads it, the same whichever ray that is and
  /// on whatever thread: the output does not depend on the order or the threads. Not
  /// thread-safe against tracing: call it before the rays that read it.
  BounceCachePlan plan_bounce_cache(const BounceCacheSettings& settings);
  /// Forgets the entries gathered so far (they are gathered again, to the same values, when next
  /// read): a bake calls it after its calibration, so that the rays it counts do not depend on
  /// which entries the calibration's sample (chosen by thread count) happened to read.
  void reset_bounce_cache();
  /// The points a bounce cache of `settings` would place on `scene` and its cell, without
  /// building one (BakeEstimate): the plan's figures, entries excepted (0).
  static BounceCachePlan bounce_cache_size(const Scene& scene, const BounceCacheSettings& settings);

  /// Closest-hit distances from p along the unit directions `dirs`, min(t, max_distance);
  /// escaped rays give max_distance. out.size() == dirs.size().
  void closest_distances(const glm::vec3& p, std::span<const glm::vec3> dirs, float max_distance,
                         std::span<float> out) const;

  /// Unit geometric normal of a triangle (counter-clockwise front), as the tracer uses it.
  glm::vec3 face_normal(std::uint32_t mesh, std::uint32_t triangle) const;

  /// The ray offset used to leave surfaces (metres, scaled to the scene size).
  float surface_offset() const;

 private:
  struct Impl;
  explicit Tracer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Sort key of a unit direction for casting a batch of rays as coherent packets: the octant, then
/// a Morton code of the direction's position on the octahedral map, so nearby directions get
/// nearby keys. NaN or zero directions give 0.
std::uint32_t direction_order_key(const glm::vec3& d);

/// Directions i of n of a spherical Fibonacci set (z pole), rotated by the random rotation of
/// `stream` (a different rotation per stream, the same on every run).
void stratified_sphere(std::uint32_t n, std::uint64_t stream, std::span<glm::vec3> out);

}  // namespace overcast::baker
