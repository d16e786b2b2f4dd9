/* The C interface from C11 (tests/project/c_consumer.sh builds it against the installed package):
 *   c_consumer LEVEL.ovc POINTS.csv surface|point   prints the irradiance at each x,y,z,nx,ny,nz
 *                                                    line as `overcast sample` does (%.9g,%.9g,%.9g)
 *   c_consumer LEVEL.ovc --objects                   checks objects, the atlas and bad input */
#include <overcast/capi/overcast.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;
#define CHECK(cond)                                                                          \
  do {                                                                                       \
    if (!(cond)) {                                                                           \
      fprintf(stderr, "c_consumer: %s:%d: %s failed (%s)\n", __FILE__, __LINE__, #cond, ovc_last_error()); \
      ++failures;                                                                            \
    }                                                                                        \
  } while (0)

static ovc_world* open_all(const char* path) {
  ovc_world_options o;
  ovc_world_options_init(&o);
  o.worker_thread = 0;
  ovc_world* w = NULL;
  if (ovc_world_open(path, &o, &w) != OVC_OK) {
    fprintf(stderr, "c_consumer: %s\n", ovc_last_error());
    exit(1);
  }
  if (ovc_world_update_all(w) != OVC_OK || ovc_world_wait_idle(w) != OVC_OK) exit(1);
  return w;
}

static int sample(const char* level, const char* points, int surface) {
  ovc_world* w = open_all(level);
  FILE* f = fopen(points, "r");
  if (!f) return 1;
  float v[6];
  while (fscanf(f, "%f,%f,%f,%f,%f,%f", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]) == 6) {
    float e[3];
    const ovc_status s = surface ? ovc_world_static_irradiance(w, v, v + 3, 1, e) : ovc_world_irradiance(w, v, v + 3, 1, e);
    if (s != OVC_OK) {
      fprintf(stderr, "c_consumer: %s: %s\n", ovc_status_name(s), ovc_last_error());
      return 1;
    }
    printf("%.9g,%.9g,%.9g\n", (double)e[0], (double)e[1], (double)e[2]);
  }
  fclose(f);
  ovc_world_close(w);
  return 0;
}

static int objects(const char* level) {
  CHECK(ovc_api_version() == OVERCAST_C_API_VERSION);
  CHECK(strcmp(ovc_status_name(OVC_BAD_CONTAINER), "bad_container") == 0);
  /* Bad input: a missing file names itself; null and non-finite arguments are refused. */
  ovc_world* none = NULL;
  CHECK(ovc_world_open("/nonexistent/level.ovc", NULL, &none) == OVC_BAD_CONTAINER);
  CHECK(strstr(ovc_last_error(), "/nonexistent/level.ovc") != NULL);
  CHECK(none == NULL);
  CHECK(ovc_world_open(NULL, NULL, &none) == OVC_INVALID_ARGUMENT);

  ovc_world* w = open_all(level);
  ovc_world_stats st;
  memset(&st, 0, sizeof st);
  st.struct_size = sizeof st;
  CHECK(ovc_world_get_stats(w, &st) == OVC_OK);
  CHECK(st.cells > 0 && st.resident_cells == st.cells && st.probes > 0);
  CHECK(st.resident_bytes <= st.budget_bytes);
  const float nan_point[3] = {NAN, 0.0f, 0.0f}, up[3] = {0.0f, 1.0f, 0.0f};
  float e[3];
  CHECK(ovc_world_irradiance(w, nan_point, up, 1, e) == OVC_INVALID_ARGUMENT);
  CHECK(ovc_world_irradiance(w, up, up, 1, NULL) == OVC_INVALID_ARGUMENT);

  /* An object: evaluated once when added, not again until it moves; its block is listed once. */
  ovc_obb box;
  memset(&box, 0, sizeof box);
  box.center[1] = 1.0f;
  box.axis[0][0] = box.axis[1][1] = box.axis[2][2] = 1.0f;
  box.half_extents[0] = box.half_extents[1] = box.half_extents[2] = 0.5f;
  uint32_t id = 0, evaluated = 99, block = 99, origin[3];
  CHECK(ovc_world_add_object(w, &box, &id) == OVC_OK && id != 0);
  CHECK(ovc_world_update_objects(w, 1, &evaluated) == OVC_OK && evaluated == 1);
  CHECK(ovc_world_update_objects(w, 1, &evaluated) == OVC_OK && evaluated == 0);
  CHECK(ovc_world_object_block(w, id, &block, origin) == OVC_OK);
  uint32_t changed[4];
  size_t count = 0;
  CHECK(ovc_world_take_changed_blocks(w, changed, 4, &count) == OVC_OK && count == 1 && changed[0] == block);
  CHECK(ovc_world_take_changed_blocks(w, changed, 4, &count) == OVC_OK && count == 0);
  /* The block in its GPU packing: every texel's DC luminance positive (lit), the padding float 0. */
  float texels[OVC_BLOCK_FLOATS];
  CHECK(ovc_world_atlas_block(w, block, texels, OVC_BLOCK_FLOATS) == OVC_OK);
  for (unsigned k = 0; k < 8; ++k) {
    CHECK(texels[k * OVC_TEXEL_FLOATS + 1] > 0.0f);   /* coefficient 0, green */
    CHECK(texels[k * OVC_TEXEL_FLOATS + 27] == 0.0f); /* the 28th float */
  }
  CHECK(ovc_world_atlas_block(w, block, texels, 10) == OVC_INVALID_ARGUMENT);
  ovc_atlas_info info;
  info.struct_size = sizeof info;
  CHECK(ovc_world_get_atlas_info(w, &info) == OVC_OK && info.planes == OVC_ATLAS_PLANES && info.capacity_blocks >= 1);
  CHECK(origin[0] + 2 <= info.width && origin[1] + 2 <= info.height && origin[2] + 2 <= info.depth);
  /* Moving it re-evaluates it; a bad box is refused; removed, it is unknown. */
  box.center[0] = 2.0f;
  CHECK(ovc_world_set_object_box(w, id, &box) == OVC_OK);
  CHECK(ovc_world_update_objects(w, 1, &evaluated) == OVC_OK && evaluated == 1);
  box.axis[0][0] = 3.0f;
  CHECK(ovc_world_set_object_box(w, id, &box) == OVC_INVALID_ARGUMENT);
  CHECK(ovc_world_remove_object(w, id) == OVC_OK);
  CHECK(ovc_world_remove_object(w, id) == OVC_INVALID_ARGUMENT);
  CHECK(ovc_world_object_block(w, id, &block, NULL) == OVC_INVALID_ARGUMENT);
  ovc_world_close(w);
  if (failures == 0) printf("c_consumer: objects, atlas and bad input ok\n");
  return failures == 0 ? 0 : 1;
}

int main(int argc, char** argv) {
  if (argc == 3 && strcmp(argv[2], "--objects") == 0) return objects(argv[1]);
  if (argc == 4) return sample(argv[1], argv[2], strcmp(argv[3], "surface") == 0);
  fprintf(stderr, "usage: c_consumer LEVEL.ovc POINTS.csv surface|point | c_consumer LEVEL.ovc --objects\n");
  return 2;
}
