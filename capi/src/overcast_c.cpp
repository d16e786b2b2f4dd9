// The C interface (capi/include/overcast/capi/overcast.h) over runtime::World: argument checks,
// the World's codes mapped 1:1, and no exception past the boundary.
#include <overcast/capi/overcast.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include <overcast/runtime/atlas.hpp>
#include <overcast/runtime/world.hpp>

struct ovc_world {
  std::unique_ptr<overcast::runtime::World> world;
  std::vector<std::uint32_t> changed;  // taken from the World, not yet handed out
  std::vector<std::uint32_t> scratch;
};

namespace {

using overcast::runtime::Errc;

thread_local std::string g_last_error;

ovc_status fail(ovc_status s, std::string message) {
  g_last_error = std::move(message);
  return s;
}

ovc_status from(const overcast::runtime::Error& e) {
  return fail(static_cast<ovc_status>(static_cast<std::uint8_t>(e.code)), e.message);
}

// Runs `body`, turning an escaping exception (out of memory, mostly) into OVC_INTERNAL.
template <class F>
ovc_status guarded(F&& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return fail(OVC_INTERNAL, "out of memory");
  } catch (const std::exception& e) {
    return fail(OVC_INTERNAL, e.what());
  } catch (...) {
    return fail(OVC_INTERNAL, "unknown failure");
  }
}

// guarded(body(world)) for the calls whose only pointer is the world.
template <class F>
ovc_status on_world(ovc_world* world, F&& body) {
  return guarded([&] { return world ? body(*world->world) : fail(OVC_INVALID_ARGUMENT, "world: null"); });
}

bool finite3(const float* v) { return v && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

glm::vec3 vec(const float* v) { return {v[0], v[1], v[2]}; }

ovc_status read_obb(const ovc_obb* in, overcast::runtime::Obb& out) {
  if (!in) return fail(OVC_INVALID_ARGUMENT, "box: null");
  if (!finite3(in->center) || !finite3(in->half_extents) || !finite3(in->axis[0]) || !finite3(in->axis[1]) ||
      !finite3(in->axis[2])) {
    return fail(OVC_INVALID_ARGUMENT, "box: a centre, axis or half extent is not finite");
  }
  out.center = vec(in->center);
  for (int a = 0; a < 3; ++a) {
    out.axis[a] = vec(in->axis[a]);
    const float len = glm::length(out.axis[a]);
    if (std::abs(len - 1.0f) > 1e-3f) return fail(OVC_INVALID_ARGUMENT, "box: axis " + std::to_string(a) + " is not a unit vector");
  }
  out.half_extents = vec(in->half_extents);
  if (out.half_extents.x < 0.0f || out.half_extents.y < 0.0f || out.half_extents.z < 0.0f) {
    return fail(OVC_INVALID_ARGUMENT, "box: a half extent is negative");
  }
  return OVC_OK;
}

ovc_status irradiance_query(const ovc_world* w, const float* point, const float* normal, std::int32_t occlusion,
                            float* out, bool surface) {
  if (!w || !out) return fail(OVC_INVALID_ARGUMENT, "world or out_rgb: null");
  if (!finite3(point) || !finite3(normal)) return fail(OVC_INVALID_ARGUMENT, "point or normal: null or not finite");
  glm::vec3 n = vec(normal);
  const float len = glm::length(n);
  if (!(len > 0.0f) || !std::isfinite(len)) return fail(OVC_INVALID_ARGUMENT, "normal: zero length");
  n /= len;
  overcast::runtime::WeightOptions opt;
  opt.occlusion = occlusion != 0;
  auto e = surface ? w->world->static_irradiance(vec(point), n, opt) : w->world->irradiance(vec(point), n, opt);
  if (!e) return from(e.error());
  out[0] = e->x;
  out[1] = e->y;
  out[2] = e->z;
  return OVC_OK;
}

}  // namespace

extern "C" {

uint32_t ovc_api_version(void) { return OVERCAST_C_API_VERSION; }

const char* ovc_status_name(ovc_status status) {
  if (status == OVC_INTERNAL) return "internal";
  if (status >= OVC_OK && status <= OVC_LOAD_FAILED) return overcast::runtime::errc_name(static_cast<Errc>(status));
  return "unknown";
}

const char* ovc_last_error(void) { return g_last_error.c_str(); }

void ovc_world_options_init(ovc_world_options* options) {
  if (!options) return;
  const overcast::runtime::WorldOptions d;
  options->struct_size = sizeof(ovc_world_options);
  options->atlas_blocks = d.atlas_blocks;
  options->budget_bytes = d.budget_bytes;
  options->worker_thread = d.worker_thread ? 1 : 0;
}

ovc_status ovc_world_open(const char* path, const ovc_world_options* options, ovc_world** out) {
  return guarded([&] {
    if (!path || !out) return fail(OVC_INVALID_ARGUMENT, "path or out: null");
    *out = nullptr;
    overcast::runtime::WorldOptions wo;
    if (options) {
      // Only the fields the caller's struct holds (an older, shorter struct keeps the defaults).
      if (options->struct_size < offsetof(ovc_world_options, atlas_blocks) + sizeof(uint32_t)) {
        return fail(OVC_INVALID_ARGUMENT, "options: struct_size " + std::to_string(options->struct_size) +
                                              " is too small (use ovc_world_options_init)");
      }
      wo.atlas_blocks = options->atlas_blocks;
      if (options->struct_size >= offsetof(ovc_world_options, budget_bytes) + sizeof(uint64_t)) {
        wo.budget_bytes = options->budget_bytes;
      }
      if (options->struct_size >= offsetof(ovc_world_options, worker_thread) + sizeof(int32_t)) {
        wo.worker_thread = options->worker_thread != 0;
      }
    }
    auto world = overcast::runtime::World::open(path, wo);
    if (!world) return from(world.error());
    auto handle = std::make_unique<ovc_world>();
    handle->world = std::move(*world);
    *out = handle.release();
    return OVC_OK;
  });
}

void ovc_world_close(ovc_world* world) { delete world; }

ovc_status ovc_world_update(ovc_world* world, const float camera[3], float radius) {
  return on_world(world, [&](overcast::runtime::World& w) {
    if (!finite3(camera)) return fail(OVC_INVALID_ARGUMENT, "camera: null or not finite");
    if (!(radius >= 0.0f) || !std::isfinite(radius)) return fail(OVC_INVALID_ARGUMENT, "radius: not a finite number >= 0");
    w.update(vec(camera), radius);
    return OVC_OK;
  });
}

ovc_status ovc_world_update_all(ovc_world* world) {
  return on_world(world, [](overcast::runtime::World& w) {
    w.update_all();
    return OVC_OK;
  });
}

ovc_status ovc_world_wait_idle(ovc_world* world) {
  return on_world(world, [](overcast::runtime::World& w) {
    w.wait_idle();
    return OVC_OK;
  });
}

ovc_status ovc_world_get_stats(const ovc_world* world, ovc_world_stats* out) {
  return guarded([&] {
    if (!world || !out) return fail(OVC_INVALID_ARGUMENT, "world or out: null");
    if (out->struct_size < sizeof(ovc_world_stats)) {
      return fail(OVC_INVALID_ARGUMENT, "stats: struct_size " + std::to_string(out->struct_size) + " is too small");
    }
    const overcast::runtime::StreamingStats s = world->world->streaming().stats();
    out->cells = static_cast<uint32_t>(world->world->cell_count());
    out->resident_cells = static_cast<uint32_t>(world->world->resident_cells().size());
    out->meshes = static_cast<uint32_t>(world->world->mesh_count());
    out->probes = world->world->probe_count();
    out->budget_bytes = s.budget_bytes;
    out->resident_bytes = s.resident_bytes;
    out->peak_bytes = s.peak_bytes;
    out->fixed_bytes = s.fixed_bytes;
    out->loads = s.loads;
    out->evictions = s.evictions;
    out->load_failures = s.load_failures;
    return OVC_OK;
  });
}

ovc_status ovc_world_irradiance(const ovc_world* world, const float point[3], const float normal[3], int32_t occlusion,
                                float out_rgb[3]) {
  return guarded([&] { return irradiance_query(world, point, normal, occlusion, out_rgb, false); });
}

ovc_status ovc_world_static_irradiance(const ovc_world* world, const float point[3], const float normal[3],
                                       int32_t occlusion, float out_rgb[3]) {
  return guarded([&] { return irradiance_query(world, point, normal, occlusion, out_rgb, true); });
}

ovc_status ovc_world_add_object(ovc_world* world, const ovc_obb* box, uint32_t* out_id) {
  return guarded([&] {
    if (!world || !out_id) return fail(OVC_INVALID_ARGUMENT, "world or out_id: null");
    overcast::runtime::Obb b;
    if (const ovc_status s = read_obb(box, b); s != OVC_OK) return s;
    auto id = world->world->add_object(b);
    if (!id) return from(id.error());
    *out_id = *id;
    return OVC_OK;
  });
}

ovc_status ovc_world_set_object_box(ovc_world* world, uint32_t id, const ovc_obb* box) {
  return on_world(world, [&](overcast::runtime::World& w) {
    overcast::runtime::Obb b;
    if (const ovc_status s = read_obb(box, b); s != OVC_OK) return s;
    auto r = w.set_object_box(id, b);
    return r ? OVC_OK : from(r.error());
  });
}

ovc_status ovc_world_remove_object(ovc_world* world, uint32_t id) {
  return on_world(world, [&](overcast::runtime::World& w) {
    auto r = w.remove_object(id);
    return r ? OVC_OK : from(r.error());
  });
}

ovc_status ovc_world_update_objects(ovc_world* world, int32_t occlusion, uint32_t* out_evaluated) {
  return on_world(world, [&](overcast::runtime::World& w) {
    overcast::runtime::WeightOptions opt;
    opt.occlusion = occlusion != 0;
    const std::size_t n = w.update_objects(opt);
    if (out_evaluated) *out_evaluated = static_cast<uint32_t>(n);
    return OVC_OK;
  });
}

ovc_status ovc_world_get_atlas_info(const ovc_world* world, ovc_atlas_info* out) {
  return guarded([&] {
    if (!world || !out) return fail(OVC_INVALID_ARGUMENT, "world or out: null");
    if (out->struct_size < sizeof(ovc_atlas_info)) {
      return fail(OVC_INVALID_ARGUMENT, "atlas info: struct_size " + std::to_string(out->struct_size) + " is too small");
    }
    const overcast::runtime::VolumeAtlas& a = world->world->atlas();
    out->width = a.width();
    out->height = a.height();
    out->depth = a.depth();
    out->planes = overcast::runtime::kGpuTexelPlanes;
    out->capacity_blocks = a.stats().capacity_blocks;
    return OVC_OK;
  });
}

ovc_status ovc_world_object_block(const ovc_world* world, uint32_t id, uint32_t* out_block, uint32_t out_origin[3]) {
  return guarded([&] {
    if (!world || !out_block) return fail(OVC_INVALID_ARGUMENT, "world or out_block: null");
    const std::int64_t b = world->world->atlas().block_of(id);
    if (b < 0) return fail(OVC_INVALID_ARGUMENT, "object " + std::to_string(id) + " is not in the atlas");
    *out_block = static_cast<uint32_t>(b);
    if (out_origin) {
      const auto o = world->world->atlas().block_origin(*out_block);
      std::copy(o.begin(), o.end(), out_origin);
    }
    return OVC_OK;
  });
}

ovc_status ovc_world_atlas_block(const ovc_world* world, uint32_t block, float* out, size_t out_floats) {
  return guarded([&] {
    if (!world || !out) return fail(OVC_INVALID_ARGUMENT, "world or out: null");
    if (out_floats < OVC_BLOCK_FLOATS) {
      return fail(OVC_INVALID_ARGUMENT, "out: " + std::to_string(out_floats) + " floats, a block needs " +
                                            std::to_string(OVC_BLOCK_FLOATS));
    }
    const overcast::runtime::VolumeAtlas& a = world->world->atlas();
    if (block >= a.stats().capacity_blocks) {
      return fail(OVC_INVALID_ARGUMENT, "block " + std::to_string(block) + " is past the atlas' " +
                                            std::to_string(a.stats().capacity_blocks));
    }
    static_assert(std::tuple_size_v<overcast::runtime::GpuTexel> == OVC_TEXEL_FLOATS);
    static_assert(OVC_BLOCK_FLOATS == 8 * OVC_TEXEL_FLOATS);
    const auto texels = a.gpu_block(block);
    for (std::size_t k = 0; k < texels.size(); ++k) std::memcpy(out + k * OVC_TEXEL_FLOATS, texels[k].data(), sizeof texels[k]);
    return OVC_OK;
  });
}

ovc_status ovc_world_take_changed_blocks(ovc_world* world, uint32_t* out, size_t capacity, size_t* out_count) {
  return guarded([&] {
    if (!world || !out_count || (!out && capacity > 0)) return fail(OVC_INVALID_ARGUMENT, "world, out or out_count: null");
    world->world->take_changed_blocks(world->scratch);
    if (!world->scratch.empty()) {
      world->changed.insert(world->changed.end(), world->scratch.begin(), world->scratch.end());
      std::sort(world->changed.begin(), world->changed.end());
      world->changed.erase(std::unique(world->changed.begin(), world->changed.end()), world->changed.end());
    }
    const std::size_t n = std::min(capacity, world->changed.size());
    std::copy_n(world->changed.begin(), n, out);
    world->changed.erase(world->changed.begin(), world->changed.begin() + static_cast<std::ptrdiff_t>(n));
    *out_count = n;
    return OVC_OK;
  });
}

}  // extern "C"
