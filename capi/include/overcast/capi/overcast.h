/* overcast's C interface to the runtime (libovercast_c): stream a baked level and light points
 * and dynamic objects from it, from C, C#, Rust, Python (ctypes) or a plug-in ABI.
 *
 * Rules of the interface (version OVERCAST_C_API_VERSION):
 *  - Handles are opaque; no C++ type crosses it. Structs that may grow start with `struct_size`
 *    (set it with the *_init function or to sizeof): a library reads and writes only the fields
 *    that size covers, so programs built against an older header keep working.
 *  - Every call that can fail returns an ovc_status; on failure ovc_last_error() gives a message
 *    naming the file, value or object involved (this thread's last failure). Nothing throws.
 *  - Codes and their names are the runtime's (runtime::Errc, `overcast` prints the same names):
 *    values are frozen, new ones are appended.
 *  - One ovc_world is used by one thread at a time (its loads may run on its own worker).
 *  - Numbers: metres, linear RGB; irradiance in W m^-2 of the bake's units (pi x radiance under
 *    a uniform sky of that radiance), the same as `overcast sample` prints.
 */
#ifndef OVERCAST_CAPI_OVERCAST_H
#define OVERCAST_CAPI_OVERCAST_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif
/* The library is built with hidden symbols; what this header declares is its interface. */
#if defined(__GNUC__)
#pragma GCC visibility push(default)
#endif

#define OVERCAST_C_API_VERSION 1u

typedef enum ovc_status {
  OVC_OK = 0,
  OVC_OVER_BUDGET = 1,      /* "over_budget": the level's fixed bytes exceed the budget */
  OVC_INVALID_ARGUMENT = 2, /* "invalid_argument": a null pointer, a non-finite number, an unknown object */
  OVC_BAD_CONTAINER = 3,    /* "bad_container": the file cannot be read or is not a valid level */
  OVC_NOT_RESIDENT = 4,     /* "not_resident": no resident probe answers the query (yet) */
  OVC_ATLAS_FULL = 5,       /* "atlas_full": every atlas block is in use */
  OVC_LOAD_FAILED = 6,      /* "load_failed": a cell's data could not be loaded */
  OVC_INTERNAL = 100        /* "internal": out of memory or another failure inside the library */
} ovc_status;

/* OVERCAST_C_API_VERSION of the library (compare with the header's). */
uint32_t ovc_api_version(void);
/* "ok", "over_budget", ... ("unknown" for other values). */
const char* ovc_status_name(ovc_status status);
/* This thread's last failure message ("" when none yet); valid until its next failing call. */
const char* ovc_last_error(void);

typedef struct ovc_world ovc_world;

typedef struct ovc_world_options {
  uint32_t struct_size;   /* sizeof(ovc_world_options) */
  uint32_t atlas_blocks;  /* atlas capacity in objects, reserved in the budget (default 256) */
  uint64_t budget_bytes;  /* hard cap on the resident bytes (default UINT64_MAX: none) */
  int32_t worker_thread;  /* non-zero (default): cells load on the World's thread; 0: inside update */
} ovc_world_options;

void ovc_world_options_init(ovc_world_options* options);

/* Maps the level at `path` (an .ovc). `options` may be NULL (defaults). */
ovc_status ovc_world_open(const char* path, const ovc_world_options* options, ovc_world** out);
void ovc_world_close(ovc_world* world); /* NULL is fine */

/* Streaming: the cells within `radius` metres of `camera` are wanted (loads start, far cells go). */
ovc_status ovc_world_update(ovc_world* world, const float camera[3], float radius);
ovc_status ovc_world_update_all(ovc_world* world); /* every cell wanted (tools) */
ovc_status ovc_world_wait_idle(ovc_world* world);  /* until queued loads are resident */

typedef struct ovc_world_stats {
  uint32_t struct_size; /* sizeof(ovc_world_stats) */
  uint32_t cells, resident_cells;
  uint32_t meshes;
  uint64_t probes;
  uint64_t budget_bytes, resident_bytes, peak_bytes, fixed_bytes;
  uint64_t loads, evictions, load_failures;
} ovc_world_stats;

ovc_status ovc_world_get_stats(const ovc_world* world, ovc_world_stats* out);

/* Irradiance (RGB, >= 0) at a point with unit normal `normal`:
 *  - ovc_world_irradiance: the point query of a dynamic object (`overcast sample --at point`);
 *  - ovc_world_static_irradiance: how static level geometry there takes its light, off the
 *    surface along the normal (`overcast sample`, both renderers).
 * occlusion != 0 uses the probes' occlusion records (the default of the CLI). */
ovc_status ovc_world_irradiance(const ovc_world* world, const float point[3], const float normal[3], int32_t occlusion,
                                float out_rgb[3]);
ovc_status ovc_world_static_irradiance(const ovc_world* world, const float point[3], const float normal[3],
                                       int32_t occlusion, float out_rgb[3]);

/* Probe-lit objects: an oriented box (unit orthogonal axes, half extents in metres). */
typedef struct ovc_obb {
  float center[3];
  float axis[3][3];
  float half_extents[3];
} ovc_obb;

ovc_status ovc_world_add_object(ovc_world* world, const ovc_obb* box, uint32_t* out_id); /* ids are never 0 */
ovc_status ovc_world_set_object_box(ovc_world* world, uint32_t id, const ovc_obb* box);
ovc_status ovc_world_remove_object(ovc_world* world, uint32_t id);
/* Evaluates the objects that moved (8 corners x the 10 nearest probes each; with occlusion, less
   each object's shadow on its surroundings, spec/lighting.md 11.1); *out_evaluated may be NULL. */
ovc_status ovc_world_update_objects(ovc_world* world, int32_t occlusion, uint32_t* out_evaluated);

/* The atlas in its GPU packing: `planes` RGBA32F 3D textures of width x height x depth texels;
 * an object's block is 2x2x2 texels at its origin. A texel is 27 SH3 RGB floats (coefficient i,
 * channel c at 3 i + c) and a zero, spread over the planes: float 4 k + j of a texel is channel j
 * of plane k. */
#define OVC_ATLAS_PLANES 7u
#define OVC_TEXEL_FLOATS 28u                      /* 4 x OVC_ATLAS_PLANES */
#define OVC_BLOCK_FLOATS 224u                     /* a block: 8 texels of OVC_TEXEL_FLOATS */

typedef struct ovc_atlas_info {
  uint32_t struct_size; /* sizeof(ovc_atlas_info) */
  uint32_t width, height, depth;
  uint32_t planes;
  uint32_t capacity_blocks;
} ovc_atlas_info;

ovc_status ovc_world_get_atlas_info(const ovc_world* world, ovc_atlas_info* out);
/* The block object `id` occupies, and its texel origin (out_origin may be NULL). */
ovc_status ovc_world_object_block(const ovc_world* world, uint32_t id, uint32_t* out_block, uint32_t out_origin[3]);
/* Block `block`'s 8 texels, corner k = origin + (k & 1, (k >> 1) & 1, (k >> 2) & 1), in
 * `out` (OVC_BLOCK_FLOATS floats). */
ovc_status ovc_world_atlas_block(const ovc_world* world, uint32_t block, float* out, size_t out_floats);
/* The blocks update_objects rewrote since they were last taken, ascending, for a partial upload:
 * up to `capacity` of them into `out`, *out_count how many; call again until *out_count is 0
 * (what did not fit is kept for the next call). */
ovc_status ovc_world_take_changed_blocks(ovc_world* world, uint32_t* out, size_t capacity, size_t* out_count);

#if defined(__GNUC__)
#pragma GCC visibility pop
#endif
#ifdef __cplusplus
}
#endif

#endif /* OVERCAST_CAPI_OVERCAST_H */
