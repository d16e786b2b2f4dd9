// The Python module `overcast` (its compiled half, overcast._overcast; python/overcast/__init__.py
// re-exports it). Each function calls the library code the command line calls (tools/overcast/
// tools_*.hpp, baker::bake, format::write_bake_file), so for the same inputs both give the same
// numbers and the same bytes. Records are NumPy views of the container's mapping, not copies.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/estimate.hpp>
#include <overcast/baker/lights.hpp>
#include <overcast/baker/scene.hpp>
#include <overcast/baker/sky.hpp>
#include <overcast/codec/probe_record.hpp>
#include <overcast/codec/vertex_luminance.hpp>
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>
#include <overcast/runtime/lighting.hpp>
#include <overcast/runtime/world.hpp>
#include <overcast/version.hpp>

#include "bake_report.hpp"
#include "cli_common.hpp"
#include "tools_audit_report.hpp"
#include "tools_convert.hpp"
#include "tools_inspect.hpp"
#include "tools_memory.hpp"
#include "tools_points.hpp"
#include "scene_instances.hpp"

namespace py = pybind11;

namespace overcast::python {
namespace {

// ---- errors ---------------------------------------------------------------------------------

PyObject* g_error = nullptr;      // overcast.Error
PyObject* g_cancelled = nullptr;  // overcast.Cancelled (an Error)

/// Raises overcast.Error (or `type`) carrying what the command line would have said: the module
/// whose code it is, the code's name, the exit code the CLI gives it (cli::exit_code_for), and for
/// container errors the OVC#### number.
[[noreturn]] void raise_error(std::string_view module, std::string_view code, const std::string& message,
                              cli::Stage stage, std::optional<std::string> ovc = std::nullopt,
                              PyObject* type = nullptr, std::optional<int> exit_code = std::nullopt) {
  PyObject* t = type != nullptr ? type : g_error;
  py::object exc = py::reinterpret_borrow<py::object>(t)(message);
  exc.attr("module") = std::string(module);
  exc.attr("code") = std::string(code);
  exc.attr("exit_code") = exit_code.value_or(static_cast<int>(cli::exit_code_for(module, code, stage)));
  exc.attr("ovc") = ovc ? py::cast(*ovc) : py::none();
  exc.attr("message") = message;
  PyErr_SetObject(t, exc.ptr());
  throw py::error_already_set();
}

[[noreturn]] void raise(const format::Error& e, cli::Stage stage = cli::Stage::kReading) {
  raise_error("format", format::name(e.code), e.message, stage, format::error_code_name(e.code));
}
[[noreturn]] void raise(const baker::Error& e, cli::Stage stage = cli::Stage::kReading) {
  raise_error("baker", baker::name(e.code), e.message, stage, std::nullopt,
              e.code == baker::ErrorCode::kCancelled ? g_cancelled : nullptr);
}
[[noreturn]] void raise(const runtime::Error& e, cli::Stage stage = cli::Stage::kReading) {
  raise_error("runtime", runtime::name(e.code), e.message, stage);
}
/// A refused argument of a Python call: the CLI's bad-input code (exit 2).
[[noreturn]] void raise_argument(const std::string& message) {
  raise_error("format", format::name(format::ErrorCode::kInvalidArgument), message, cli::Stage::kReading,
              format::error_code_name(format::ErrorCode::kInvalidArgument));
}

template <class R>
auto value_or_raise(R&& r, cli::Stage stage = cli::Stage::kReading) {
  if (!r) raise(r.error(), stage);
  return std::move(*r);
}

/// nlohmann JSON -> Python objects (dict, list, int, float, str, bool, None).
template <class Json>
py::object to_python(const Json& j) {
  // Imported per call (a dict lookup in sys.modules): a static py::object would outlive the
  // interpreter at exit.
  return py::module_::import("json").attr("loads")(j.dump());
}

// ---- array arguments ------------------------------------------------------------------------

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

/// An (N, cols) float array, or raises naming `what`.
FloatArray rows_of(const py::handle& obj, py::ssize_t cols, const char* what) {
  FloatArray a = FloatArray::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(1) != cols) {
    PyErr_Clear();
    raise_argument(std::string(what) + ": expected an array of shape (N, " + std::to_string(cols) + ")");
  }
  return a;
}

// ---- Level: an opened container ---------------------------------------------------------------

struct Level {
  Level(std::string p, format::Container c) : path(std::move(p)), container(std::move(c)) {}
  std::string path;
  format::Container container;
  format::LightingView view;
  std::unique_ptr<runtime::World> world;  // on the container's mapping, opened on the first sample()

  const runtime::World& sampling_world() {
    if (!world) world = value_or_raise(tools::open_sampling_world(container.bytes(), path));
    return *world;
  }
};

/// A read-only NumPy view of `count` records starting at `data`, kept alive by `owner` (the
/// Level, which holds the mapping).
py::array view_of(const py::dtype& dtype, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                  const void* data, const py::object& owner) {
  py::array a(dtype, std::move(shape), std::move(strides), data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

template <class T>
const void* first(std::span<const T> s) {
  static const T kEmpty{};
  return s.empty() ? static_cast<const void*>(&kEmpty) : static_cast<const void*>(s.data());
}

std::unique_ptr<Level> open_level(const std::string& path) {
  auto c = format::Container::open(path);
  if (!c) {
    format::Error e = c.error();
    e.message = path + ": " + e.message;
    raise(e);
  }
  auto level = std::make_unique<Level>(path, std::move(*c));
  auto v = format::view_lighting(level->container);
  if (!v) {
    format::Error e = v.error();
    e.message = path + ": " + e.message;
    raise(e);
  }
  level->view = std::move(*v);
  return level;
}

py::dict layout_dict(const format::LightingView& v) {
  const format::ProbeLayoutHeader& l = v.layout;
  py::dict d;
  d["kind"] = l.kind == static_cast<std::uint32_t>(format::ProbeLayoutKind::kGrid) ? "grid" : "explicit";
  d["probe_count"] = l.probe_count;
  d["origin"] = py::make_tuple(l.origin[0], l.origin[1], l.origin[2]);
  d["spacing"] = py::make_tuple(l.spacing[0], l.spacing[1], l.spacing[2]);
  d["dims"] = py::make_tuple(l.dims[0], l.dims[1], l.dims[2]);
  d["occlusion_max_distance"] = l.occlusion_max_distance;
  return d;
}

py::array sample(Level& level, const py::handle& points, const std::string& at, bool occlusion) {
  if (at != "surface" && at != "point") raise_argument("at: expected 'surface' or 'point', got '" + at + "'");
  FloatArray a = rows_of(points, 6, "points");
  std::vector<tools::SamplePoint> pts(static_cast<std::size_t>(a.shape(0)));
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    const glm::vec3 p(r(i, 0), r(i, 1), r(i, 2)), n(r(i, 3), r(i, 4), r(i, 5));
    const auto point = tools::sample_point(p, n);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !point) {
      raise_argument("points[" + std::to_string(i) + "]: expected a finite position and a finite non-zero normal");
    }
    pts[static_cast<std::size_t>(i)] = *point;
  }
  const runtime::World& w = level.sampling_world();
  if (const auto warning = tools::extrapolation_warning(w, pts)) {
    if (PyErr_WarnEx(PyExc_UserWarning, warning->c_str(), 1) != 0) throw py::error_already_set();
  }
  auto e = tools::sample_irradiance(w, pts, at == "surface", occlusion);
  if (!e) {
    runtime::Error err = e.error();
    err.message = level.path + ": " + err.message + " (the file has no valid probes)";
    raise(err);
  }
  py::array_t<float> out({static_cast<py::ssize_t>(pts.size()), py::ssize_t{3}});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < e->size(); ++i) {
    const auto row = static_cast<py::ssize_t>(i);
    o(row, 0) = (*e)[i].x;
    o(row, 1) = (*e)[i].y;
    o(row, 2) = (*e)[i].z;
  }
  return out;
}

/// `container`: the file already open (Level.audit), else audit_report opens `path`.
py::object audit(const std::string& path, const format::Container* container, const std::string& budget,
                 const py::object& camera_path, std::optional<float> radius, std::uint32_t atlas_blocks,
                 std::uint32_t slot_probes) {
  tools::AuditRequest request;
  request.file = path;
  request.budget = budget;
  request.radius = radius;
  request.atlas_blocks = atlas_blocks;
  request.slot_probes = slot_probes;
  if (radius && !(*radius >= 0.0f && *radius <= 1e7f)) raise_argument("radius: expected 0 to 1e7 metres");
  if (py::isinstance<py::str>(camera_path)) {
    const auto file = camera_path.cast<std::string>();
    bool ok = false;
    const std::string text = cli::read_text(file, ok);
    if (!ok) raise_error("format", "io", file + ": cannot read the camera path", cli::Stage::kReading, "OVC0001");
    request.camera_path = value_or_raise(tools::parse_camera_path(text, file));
  } else if (!camera_path.is_none()) {
    FloatArray a = rows_of(camera_path, 3, "camera_path");
    auto r = a.unchecked<2>();
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      const glm::vec3 p(r(i, 0), r(i, 1), r(i, 2));
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        raise_argument("camera_path[" + std::to_string(i) + "]: not a finite position");
      }
      request.camera_path.push_back(p);
    }
  }
  bool internal = false;
  format::Result<tools::AuditReport> report = format::Error{};
  {
    py::gil_scoped_release release;
    report = container != nullptr ? tools::audit_report(request, *container, internal) : tools::audit_report(request, internal);
  }
  if (!report) {
    if (internal) raise_error("format", "internal", report.error().message, cli::Stage::kReading);
    raise(report.error());
  }
  for (const std::string& w : report->warnings) {
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
  }
  return to_python(tools::audit_json(*report));
}

/// Per mesh of the bake, its vertices as the baker saw them in `scene` and the irradiance each is
/// shaded with (tools::static_vertex_irradiance: what `overcast export` writes).
py::list vertex_lighting(Level& level, const std::string& scene_path, bool any_scene) {
  auto scene = value_or_raise(baker::load_gltf(scene_path, {.drop_degenerate_triangles = true}));
  if (const std::string problem = cli::check_scene(level.view.metadata_json, level.path, scene_path, scene.source_hash);
      !problem.empty()) {
    if (!any_scene) raise_argument(problem + " (any_scene=True uses it anyway)");
    if (PyErr_WarnEx(PyExc_UserWarning, problem.c_str(), 1) != 0) throw py::error_already_set();
  }
  const tools::SceneInstances instances(scene);
  const runtime::World& world = level.sampling_world();
  py::list out;
  for (std::size_t mi = 0; mi < level.view.meshes.size(); ++mi) {
    const format::MeshEntry& e = level.view.meshes[mi];
    const baker::MeshInstance* instance = instances.find(e);
    if (instance == nullptr) {
      raise_argument(scene_path + ": node " + std::to_string(e.gltf_node) + " mesh " + std::to_string(e.gltf_mesh) +
                     " primitive " + std::to_string(e.gltf_primitive) + " does not match the bake (is it the baked scene?)");
    }
    const baker::MeshInstance& m = *instance;
    const bool by_probes = format::mesh_lighting_of(level.view, mi) == format::MeshLighting::kProbes;
    const auto v = static_cast<py::ssize_t>(e.vertex_count);
    py::array_t<float> positions({v, py::ssize_t{3}}), normals({v, py::ssize_t{3}}), irradiance({v, py::ssize_t{3}});
    auto po = positions.mutable_unchecked<2>();
    auto no = normals.mutable_unchecked<2>();
    auto eo = irradiance.mutable_unchecked<2>();
    std::size_t fallback = 0;
    for (py::ssize_t j = 0; j < v; ++j) {
      const auto k = static_cast<std::size_t>(j);
      bool no_probe = false;
      const glm::vec3 irr = tools::static_vertex_irradiance(world, level.view.vertices[e.first_vertex + k],
                                                            level.view.vertex_record_version, m.positions[k],
                                                            m.normals[k], by_probes, no_probe);
      fallback += no_probe;
      for (int c = 0; c < 3; ++c) {
        po(j, c) = m.positions[k][c];
        no(j, c) = m.normals[k][c];
        eo(j, c) = irr[c];
      }
    }
    py::dict d;
    d["node"] = e.gltf_node;
    d["mesh"] = e.gltf_mesh;
    d["primitive"] = e.gltf_primitive;
    d["instance"] = e.gltf_instance;
    d["lighting"] = by_probes ? "probes" : "vertex";
    d["positions"] = positions;
    d["normals"] = normals;
    d["irradiance"] = irradiance;
    d["no_probe_vertices"] = fallback;
    out.append(d);
  }
  return out;
}

// ---- bake -----------------------------------------------------------------------------------

struct BakeKeywords {
  std::string sky = "cie-overcast:1";
  float spacing = 1.0f;
  std::optional<std::vector<float>> bounds;
  std::optional<py::object> probes;
  std::uint32_t rays = 256, probe_rays_max = 0, bounces = baker::kDefaultBounces, occlusion_rays = 256;
  float probe_noise = 0.1f;
  std::string vertex_lighting = "all", mesh_lighting = "auto", light_sources = "auto", occlusion_model = "box";
  std::string bounce_cache = "on";
  float cell = 16.0f;
  unsigned threads = 0;
  std::uint64_t seed = 1;
  bool keep_authoring = false;
  std::optional<std::string> max_memory;
};

/// Runs the progress callback under the GIL; a False return, an exception or a pending signal
/// (Ctrl-C) stops the bake. The first exception is kept to be raised once bake() has returned.
struct ProgressBridge {
  py::object callback;
  std::atomic<bool> cancel{false};
  std::optional<py::error_already_set> error;
  bool returned_false = false;

  void check_signals() {
    if (PyErr_CheckSignals() != 0) {
      if (!error) error.emplace();
      cancel.store(true);
    }
  }
  void call(std::string_view phase, double fraction) {
    py::gil_scoped_acquire gil;
    check_signals();
    if (cancel.load() || callback.is_none()) return;
    try {
      py::object r = callback(std::string(phase), fraction);
      if (!r.is_none() && !r.cast<bool>()) {
        returned_false = true;
        cancel.store(true);
      }
    } catch (py::error_already_set& e) {
      if (!error) error.emplace(std::move(e));
      cancel.store(true);
    }
  }
};

py::object bake(const std::string& scene_path, const std::string& output, const BakeKeywords& k,
                const py::object& progress) {
  auto scene = value_or_raise(baker::load_gltf(scene_path));
  auto sky = value_or_raise(baker::Sky::parse(k.sky));
  baker::BakeSettings s;
  s.spacing = k.spacing;
  const auto sources = baker::parse_light_sources(k.light_sources);
  if (!sources) raise_argument("light_sources: expected auto, sky, lights or both, got '" + k.light_sources + "'");
  s.light_sources = *sources;
  if (auto used = baker::resolve_light_sources(s.light_sources, scene); !used) {
    baker::Error e = used.error();
    e.message = scene_path + ": " + e.message;
    raise(e);
  }
  if (k.bounds) {
    const std::vector<float>& b = *k.bounds;
    if (b.size() != 6) raise_argument("bounds: expected (x0, y0, z0, x1, y1, z1)");
    const glm::vec3 lo(b[0], b[1], b[2]), hi(b[3], b[4], b[5]);
    if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) raise_argument("bounds: expected min <= max");
    s.bounds = std::make_pair(lo, hi);
  }
  if (k.probes && !k.probes->is_none()) {
    if (py::isinstance<py::str>(*k.probes)) {
      s.probes = value_or_raise(baker::load_probe_positions(k.probes->cast<std::string>()));
    } else {
      FloatArray a = rows_of(*k.probes, 3, "probes");
      auto r = a.unchecked<2>();
      for (py::ssize_t i = 0; i < a.shape(0); ++i) s.probes.emplace_back(r(i, 0), r(i, 1), r(i, 2));
    }
  }
  if (!(k.spacing > 0.0f)) raise_argument("spacing: expected a positive number of metres");
  if (!(k.cell > 0.0f)) raise_argument("cell: expected a positive number of metres");
  const auto vertex_lighting = baker::parse_vertex_lighting(k.vertex_lighting);
  if (!vertex_lighting) raise_argument("vertex_lighting: expected none or all, got '" + k.vertex_lighting + "'");
  const auto mesh_lighting = baker::parse_mesh_lighting(k.mesh_lighting);
  if (!mesh_lighting) raise_argument("mesh_lighting: expected auto, vertex or probes, got '" + k.mesh_lighting + "'");
  if (!codec::parse_occlusion_model(k.occlusion_model, s.occlusion_model))
    raise_argument("occlusion_model: expected blend or box, got '" + k.occlusion_model + "'");
  s.rays = k.rays;
  s.probe_rays_max = k.probe_rays_max;
  s.probe_noise = k.probe_noise;
  s.bounces = k.bounces;
  if (k.bounce_cache != "on" && k.bounce_cache != "off") raise_argument("bounce_cache: expected on or off, got '" + k.bounce_cache + "'");
  s.bounce_cache = k.bounce_cache == "on";
  s.occlusion_rays = k.occlusion_rays;
  s.vertex_lighting = *vertex_lighting;
  s.mesh_lighting = *mesh_lighting;
  s.cell = k.cell;
  s.threads = k.threads;
  s.seed = k.seed;
  s.keep_authoring = k.keep_authoring;

  tools::MemoryCap cap = tools::default_memory_cap();
  if (k.max_memory) {
    cap.bytes = value_or_raise(tools::parse_memory_size(*k.max_memory));
    cap.source = "max_memory";
  }
  const std::vector<std::string> warnings = baker::scale_warnings(scene, s);
  for (const std::string& w : warnings) {
    const std::string text = scene_path + ": " + w;
    if (PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 1) != 0) throw py::error_already_set();
  }
  auto estimate = value_or_raise(baker::estimate_bake(scene, sky, s));
  if (cap.bytes > 0 && estimate.memory.peak > cap.bytes) {
    raise_error("baker", "over_memory",
                scene_path + ": the bake would need about " + tools::format_bytes(estimate.memory.peak) +
                    " of memory at its peak, more than the limit of " + tools::format_bytes(cap.bytes) + " (" + cap.source +
                    "); nothing was traced or written",
                cli::Stage::kReading, std::nullopt, nullptr, static_cast<int>(cli::kExitOverBudget));
  }

  ProgressBridge bridge;
  bridge.callback = progress;
  s.cancel = &bridge.cancel;
  auto on_progress = [&](std::string_view phase, double fraction, std::uint64_t, double) { bridge.call(phase, fraction); };
  auto before_tracing = [&](const baker::BakeEstimate&) {
    bridge.call("estimate", 0.0);
    return !bridge.cancel.load();
  };
  std::optional<baker::Result<baker::BakeOutput>> result;
  {
    py::gil_scoped_release release;
    result.emplace(baker::bake(scene, sky, s, on_progress, before_tracing));
  }
  if (bridge.error) {
    bridge.error->restore();  // the callback's exception (or KeyboardInterrupt), as raised
    throw py::error_already_set();
  }
  if (!*result) {
    baker::Error e = result->error();
    if (bridge.returned_false) e.message = "bake cancelled: the progress callback returned False";
    raise(e);
  }
  if (auto written = baker::write_bake(output, **result); !written) {
    baker::Error e = written.error();
    e.message = output + ": " + e.message;
    raise(e, cli::Stage::kWriting);
  }
  nlohmann::ordered_json j;
  j["output"] = output;
  cli::put_bake_report(j, (*result)->report);  // bake --json's counts, in its order
  j["seconds"] = (*result)->report.seconds;
  j["rays_per_second"] = (*result)->report.rays_per_second;
  j["warnings"] = warnings;
  return to_python(j);
}

// ---- convert from arrays --------------------------------------------------------------------

py::object convert(const std::string& output, const py::handle& positions, const py::handle& sh,
                   const py::object& ray_directions, const py::object& ray_distances,
                   std::optional<float> occlusion_max_distance, float cell, bool keep_authoring, bool dering,
                   bool compress) {
  FloatArray p = rows_of(positions, 3, "positions");
  FloatArray c = FloatArray::ensure(sh);
  const py::ssize_t n = p.shape(0);
  if (!c || c.ndim() != 3 || c.shape(0) != n || c.shape(1) != 9 || c.shape(2) != 3) {
    PyErr_Clear();
    raise_argument("sh: expected an array of shape (N, 9, 3) (radiance SH3 per probe, RGB), N = len(positions)");
  }
  if (!(cell > 0.0f)) raise_argument("cell: expected a positive number of metres");
  if (ray_directions.is_none() != ray_distances.is_none()) raise_argument("ray_directions and ray_distances go together");
  FloatArray dirs, dists;
  std::size_t rays = 0;
  if (!ray_directions.is_none()) {
    dirs = FloatArray::ensure(ray_directions);
    dists = FloatArray::ensure(ray_distances);
    if (!dirs || !dists || dirs.ndim() != 3 || dirs.shape(0) != n || dirs.shape(2) != 3 || dists.ndim() != 2 ||
        dists.shape(0) != n || dists.shape(1) != dirs.shape(1)) {
      PyErr_Clear();
      raise_argument("rays: expected ray_directions (N, R, 3) and ray_distances (N, R), N = len(positions)");
    }
    rays = static_cast<std::size_t>(dirs.shape(1));
  }
  auto span_of = [](const FloatArray& a) {
    return a ? std::span<const float>(a.data(), static_cast<std::size_t>(a.size())) : std::span<const float>();
  };
  tools::InterchangeData data = value_or_raise(tools::interchange_from_arrays(
      static_cast<std::size_t>(n), span_of(p), span_of(c), rays, span_of(dirs), span_of(dists), occlusion_max_distance, "convert"));
  tools::ConvertOptions options;
  options.cell_size = cell;
  options.keep_authoring = keep_authoring;
  options.dering = dering;
  std::vector<tools::RecordQuality> quality;
  auto out = value_or_raise(tools::bake_from_interchange(data, options, quality));
  format::BakeWriteOptions write;
  write.compress_records = compress;
  if (auto w = format::write_bake_file(output, out, write); !w) {
    format::Error e = w.error();
    e.message = output + ": " + e.message;
    raise(e, cli::Stage::kWriting);
  }
  nlohmann::ordered_json j;
  j["output"] = output;
  j["probes"] = out.probes.size();
  j["quality"] = tools::quality_json(quality);  // convert --json's
  return to_python(j);
}

}  // namespace
}  // namespace overcast::python

PYBIND11_MODULE(_overcast, m) {
  using namespace overcast;
  using namespace overcast::python;
  m.doc() = "overcast: bake, convert, audit and sample baked ambient lighting (the compiled half of the package)";
  m.attr("__version__") = kToolVersion;

  g_error = PyErr_NewExceptionWithDoc(
      "overcast.Error",
      "An overcast failure. Attributes: message; module ('format', 'baker', 'runtime'); code, the module's code name\n"
      "('bad_section_content', 'bad_input', 'cancelled', ...); exit_code, what the command line exits with for it;\n"
      "ovc, the container error number ('OVC0011') or None.",
      PyExc_RuntimeError, nullptr);
  g_cancelled = PyErr_NewExceptionWithDoc("overcast.Cancelled",
                                          "The bake was stopped: the progress callback returned False or Ctrl-C.", g_error,
                                          nullptr);
  m.add_object("Error", py::handle(g_error));
  m.add_object("Cancelled", py::handle(g_cancelled));

  py::class_<Level>(m, "Level",
                    "A container opened read-only (overcast.open): its section table checked, every lighting section's hash\n"
                    "and consistency rule checked (format::view_lighting). The record properties are read-only NumPy views of\n"
                    "the file's mapping (no copy); they keep the Level alive.")
      .def_property_readonly("path", [](const Level& l) { return l.path; })
      .def_property_readonly("version",
                             [](const Level& l) { return py::make_tuple(l.container.version_major(), l.container.version_minor()); },
                             "(major, minor) of the container format")
      .def_property_readonly("metadata", [](const Level& l) { return to_python(nlohmann::json::parse(l.view.metadata_json, nullptr, false)); },
                             "the metadata section, parsed (None when it is not JSON)")
      .def_property_readonly("layout", [](const Level& l) { return layout_dict(l.view); },
                             "the probe layout header: kind, probe_count, origin, spacing, dims, occlusion_max_distance")
      .def("inspect", [](const Level& l) { return to_python(tools::inspect_json(l.path, l.container)); },
           "The section table, as `overcast inspect --json` prints it.")
      .def(
          "sample", [](Level& l, const py::handle& points, const std::string& at, bool occlusion) { return sample(l, points, at, occlusion); },
          py::arg("points"), py::kw_only(), py::arg("at") = "surface", py::arg("occlusion") = true,
          "Baked irradiance (N, 3) float32 at points (N, 6): x, y, z, nx, ny, nz (metres; any non-zero normal).\n"
          "at='surface' looks the probes up off the surface as the renderer lights static geometry; at='point' at the\n"
          "point itself, as for a dynamic object. occlusion=False turns the occlusion weights off. The same numbers as\n"
          "`overcast sample`; points more than a probe spacing outside the level give a UserWarning.")
      .def(
          "audit",
          [](const Level& l, const std::string& budget, const py::object& camera_path, std::optional<float> radius,
             std::uint32_t atlas_blocks, std::uint32_t slot_probes) {
            return audit(l.path, &l.container, budget, camera_path, radius, atlas_blocks, slot_probes);
          },
          py::kw_only(), py::arg("budget") = "ps4", py::arg("camera_path") = py::none(), py::arg("radius") = py::none(),
          py::arg("atlas_blocks") = runtime::WorldOptions{}.atlas_blocks,
          py::arg("slot_probes") = render::ResidencyOptions{}.slot_probes,
          "Memory audit against a budget ('ps4', 'ps4:probes=2MiB', a byte count, a budget JSON file), everything\n"
          "resident, the worst case over positions (radius), or along camera_path (a CSV file name or an (N, 3)\n"
          "array). Returns the dict `overcast audit --json` prints; 'fits' says whether it fits.")
      .def_property_readonly("probe_positions", [](const py::object& self) {
        const Level& l = self.cast<const Level&>();
        const auto n = static_cast<py::ssize_t>(l.view.probes.size());
        return view_of(py::dtype::of<float>(), {n, 3}, {sizeof(format::ProbePosition), sizeof(float)}, first(l.view.probes), self);
      }, "(N, 3) float32 view: probe positions, metres")
      .def_property_readonly("probe_flags", [](const py::object& self) {
        const Level& l = self.cast<const Level&>();
        const auto n = static_cast<py::ssize_t>(l.view.probes.size());
        const char* base = static_cast<const char*>(first(l.view.probes)) + offsetof(format::ProbePosition, flags);
        return view_of(py::dtype::of<std::uint32_t>(), {n}, {sizeof(format::ProbePosition)}, base, self);
      }, "(N,) uint32 view: probe flags (1 valid, 2 moved)")
      .def_property_readonly("probe_sh_records", [](const py::object& self) {
        const Level& l = self.cast<const Level&>();
        const auto n = static_cast<py::ssize_t>(l.view.probe_sh.size());
        return view_of(py::dtype::of<std::uint8_t>(), {n, py::ssize_t{sizeof(codec::ProbeShRecord)}},
                       {sizeof(codec::ProbeShRecord), 1}, first(l.view.probe_sh), self);
      }, "(N, 24) uint8 view: the probe SH records (spec/records/probe_sh.md)")
      .def_property_readonly("occlusion_records", [](const py::object& self) {
        const Level& l = self.cast<const Level&>();
        const auto n = static_cast<py::ssize_t>(l.view.occlusion.size());
        return view_of(py::dtype::of<std::uint64_t>(), {n}, {sizeof(codec::OcclusionRecord)}, first(l.view.occlusion), self);
      }, "(N,) uint64 view: the occlusion records (spec/records/occlusion.md); empty without occlusion")
      .def_property_readonly("vertex_records", [](const py::object& self) {
        const Level& l = self.cast<const Level&>();
        const auto n = static_cast<py::ssize_t>(l.view.vertices.size());
        return view_of(py::dtype::of<std::uint32_t>(), {n}, {sizeof(codec::VertexLuminanceRecord)}, first(l.view.vertices), self);
      }, "(V,) uint32 view: the vertex luminance records of every mesh, mesh order (spec/records/vertex_luminance.md)")
      .def_property_readonly("meshes", [](const py::object& self) {
        const Level& l = self.cast<const Level&>();
        py::list out;
        for (std::size_t i = 0; i < l.view.meshes.size(); ++i) {
          const format::MeshEntry& e = l.view.meshes[i];
          py::dict d;
          d["node"] = e.gltf_node;
          d["mesh"] = e.gltf_mesh;
          d["primitive"] = e.gltf_primitive;
          d["instance"] = e.gltf_instance;
          d["first_vertex"] = e.first_vertex;
          d["vertex_count"] = e.vertex_count;
          d["cell"] = e.cell;
          d["lighting"] = format::mesh_lighting_of(l.view, i) == format::MeshLighting::kProbes ? "probes" : "vertex";
          out.append(d);
        }
        return out;
      }, "the mesh table: per mesh its glTF node, mesh, primitive, instance, its vertex range and cell, and\n"
         "lighting ('vertex' or 'probes')")
      .def("vertex_lighting", &vertex_lighting, py::arg("scene"), py::kw_only(), py::arg("any_scene") = false,
           "Per mesh of the bake (the mesh table's order), the vertices of the baked glTF `scene` as the baker saw them\n"
           "(world space, metres, the glTF frame) and the irradiance each is shaded with, as `overcast export` writes\n"
           "it: a list of dicts with node, mesh, primitive, instance, lighting, positions (V, 3), normals (V, 3),\n"
           "irradiance (V, 3) float32 and no_probe_vertices. A scene other than the baked one is refused unless\n"
           "any_scene=True.")
      .def("probe_irradiance", [](const Level& l, std::vector<float> normal) {
        if (normal.size() != 3) raise_argument("normal: expected (x, y, z)");
        const auto n = tools::sample_point(glm::vec3(0.0f), glm::vec3(normal[0], normal[1], normal[2]));
        if (!n) raise_argument("normal: expected a finite non-zero direction");
        py::array_t<float> out({static_cast<py::ssize_t>(l.view.probe_sh.size()), py::ssize_t{3}});
        auto o = out.mutable_unchecked<2>();
        for (std::size_t i = 0; i < l.view.probe_sh.size(); ++i) {
          const glm::vec3 e = runtime::irradiance(codec::decode_probe_sh(l.view.probe_sh[i]), n->n);
          for (int c = 0; c < 3; ++c) o(static_cast<py::ssize_t>(i), c) = e[c];
        }
        return out;
      }, py::arg("normal") = std::vector<float>{0.0f, 1.0f, 0.0f},
      "(N, 3) float32: each probe's own irradiance for a surface facing `normal` (default up, +Y), from its SH alone")
      .def("probe_sh", [](const Level& l) {
        py::array_t<float> out({static_cast<py::ssize_t>(l.view.probe_sh.size()), py::ssize_t{9}, py::ssize_t{3}});
        auto o = out.mutable_unchecked<3>();
        for (std::size_t i = 0; i < l.view.probe_sh.size(); ++i) {
          const codec::Sh3Rgb sh = codec::decode_probe_sh(l.view.probe_sh[i]);
          for (std::size_t k = 0; k < 9; ++k) {
            for (int ch = 0; ch < 3; ++ch) o(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(k), ch) = sh.c[k][ch];
          }
        }
        return out;
      }, "(N, 9, 3) float32: every probe's SH3 RGB decoded (a copy)")
      .def("vertex_luminance", [](const Level& l) {
        py::array_t<float> out({static_cast<py::ssize_t>(l.view.vertices.size()), py::ssize_t{2}});
        auto o = out.mutable_unchecked<2>();
        for (std::size_t i = 0; i < l.view.vertices.size(); ++i) {
          const codec::VertexLuminance v = codec::decode_vertex_luminance(l.view.vertices[i]);
          o(static_cast<py::ssize_t>(i), 0) = v.base;
          o(static_cast<py::ssize_t>(i), 1) = v.directional;
        }
        return out;
      }, "(V, 2) float32: every vertex record decoded to (base, directional) luminance (a copy); their sum is the\n"
         "vertex's baked irradiance luminance")
      .def("__repr__", [](const Level& l) {
        return "<overcast.Level '" + l.path + "' " + std::to_string(l.view.probes.size()) + " probes, " +
               std::to_string(l.view.meshes.size()) + " meshes>";
      });

  m.def("open", &open_level, py::arg("path"),
        "Opens a container read-only and checks its lighting sections; raises overcast.Error (code and exit_code as the\n"
        "command line's) when it is not readable or not consistent.");
  m.def("inspect", [](const std::string& path) {
    auto c = format::Container::open(path);
    if (!c) {
      format::Error e = c.error();
      e.message = path + ": " + e.message;
      raise(e);
    }
    return to_python(tools::inspect_json(path, *c));
  }, py::arg("path"), "The section table, as `overcast inspect --json` prints it (reads the table only).");
  m.def("validate", [](const std::string& path) {
    format::ValidationReport r;
    {
      py::gil_scoped_release release;
      r = format::validate_file(path);
    }
    return to_python(tools::validate_json(path, r));
  }, py::arg("path"),
        "The full check of `overcast validate --json`: a dict with 'valid' and 'diagnostics'. It does not raise for an\n"
        "invalid or unreadable file: that is its answer.");
  m.def("audit",
        [](const std::string& path, const std::string& budget, const py::object& camera_path, std::optional<float> radius,
           std::uint32_t atlas_blocks, std::uint32_t slot_probes) {
          return audit(path, nullptr, budget, camera_path, radius, atlas_blocks, slot_probes);
        },
        py::arg("path"), py::kw_only(), py::arg("budget") = "ps4", py::arg("camera_path") = py::none(),
        py::arg("radius") = py::none(), py::arg("atlas_blocks") = runtime::WorldOptions{}.atlas_blocks,
        py::arg("slot_probes") = render::ResidencyOptions{}.slot_probes, "Level.audit on a path.");

  m.def("bake",
        [](const std::string& scene, const std::string& output, const std::string& sky, float spacing,
           std::optional<std::vector<float>> bounds, const py::object& probes, std::uint32_t rays,
           std::uint32_t probe_rays_max, float probe_noise, std::uint32_t bounces, const std::string& bounce_cache,
           std::uint32_t occlusion_rays, const std::string& occlusion_model, const std::string& vertex_lighting, const std::string& mesh_lighting, const std::string& light_sources,
           float cell, unsigned threads, std::uint64_t seed, bool keep_authoring, std::optional<std::string> max_memory,
           const py::object& progress) {
          BakeKeywords k;
          k.sky = sky;
          k.spacing = spacing;
          k.bounds = std::move(bounds);
          k.probes = probes;
          k.rays = rays;
          k.probe_rays_max = probe_rays_max;
          k.probe_noise = probe_noise;
          k.bounces = bounces;
          k.bounce_cache = bounce_cache;
          k.occlusion_rays = occlusion_rays;
          k.occlusion_model = occlusion_model;
          k.vertex_lighting = vertex_lighting;
          k.mesh_lighting = mesh_lighting;
          k.light_sources = light_sources;
          k.cell = cell;
          k.threads = threads;
          k.seed = seed;
          k.keep_authoring = keep_authoring;
          k.max_memory = std::move(max_memory);
          return bake(scene, output, k, progress);
        },
        py::arg("scene"), py::arg("output"), py::kw_only(), py::arg("sky") = "cie-overcast:1", py::arg("spacing") = 1.0f,
        py::arg("bounds") = py::none(), py::arg("probes") = py::none(), py::arg("rays") = 256u,
        py::arg("probe_rays_max") = 0u, py::arg("probe_noise") = 0.1f, py::arg("bounces") = baker::kDefaultBounces,
        py::arg("bounce_cache") = "on", py::arg("occlusion_rays") = 256u, py::arg("occlusion_model") = "box", py::arg("vertex_lighting") = "all", py::arg("mesh_lighting") = "auto",
        py::arg("light_sources") = "auto", py::arg("cell") = 16.0f, py::arg("threads") = 0u,
        py::arg("seed") = std::uint64_t{1}, py::arg("keep_authoring") = false, py::arg("max_memory") = py::none(),
        py::arg("progress") = py::none(),
        "Bakes a glTF scene into the container `output` (written atomically), as `overcast bake` does with the same\n"
        "settings, byte for byte. Keywords are bake's options (max_memory: '8G', '0' for no limit; probes: a .json/.csv\n"
        "file or an (N, 3) array). progress(phase, fraction) is called on this thread about 50 times a second;\n"
        "returning False stops the bake (overcast.Cancelled), as does Ctrl-C (KeyboardInterrupt). Other threads run\n"
        "while it bakes. Returns bake --json's counts.");
  m.def("convert", &convert, py::arg("output"), py::arg("positions"), py::arg("sh"), py::kw_only(),
        py::arg("ray_directions") = py::none(), py::arg("ray_distances") = py::none(),
        py::arg("occlusion_max_distance") = py::none(), py::arg("cell") = 16.0f, py::arg("keep_authoring") = false,
        py::arg("dering") = false, py::arg("compress") = false,
        "Another baker's probes to a shipping container, as `overcast convert probes.json` (spec/interchange.md):\n"
        "positions (N, 3) metres, sh (N, 9, 3) radiance SH3 RGB; optional closest-hit rays ray_directions (N, R, 3)\n"
        "and ray_distances (N, R) metres (escaped rays at occlusion_max_distance) for the occlusion fit. Returns the\n"
        "probe count and the quality report.");
}
