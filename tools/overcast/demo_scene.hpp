// The built-in scene of `overcast demo`, generated in code: a 24 m courtyard under the CIE
// overcast sky, a covered walkway on pillars along its west side, free-standing pillars, and a
// closed building on the east side whose only opening is a doorway (the "dark room": light that
// reaches its far corner through a wall would be a probe leak).
#pragma once

#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/baker/bake.hpp>
#include <overcast/baker/scene.hpp>

namespace overcast::tools {

struct DemoScene {
  /// The level, and one dynamic object in scene.dynamic_meshes: a crate that slides across the
  /// courtyard (crate_track), left out of the bake and lit through its atlas block at runtime.
  baker::Scene scene;
  baker::TranslationTrack crate_track;
  /// The demo's fly-through: look-at rows (eye, target) circling the courtyard, one per frame.
  std::vector<std::pair<glm::vec3, glm::vec3>> fly;
  glm::vec3 dark_room_point{0.0f};   ///< inside the room, 0.3 m from its back wall, metres
  glm::vec3 dark_room_normal{0.0f};  ///< facing the wall: nearest probes behind it are outside
  glm::vec3 courtyard_point{0.0f};   ///< open ground in the courtyard
  glm::vec3 camera_eye{0.0f};
  glm::vec3 camera_target{0.0f};
};

/// Deterministic; every part is a closed box (outward, counter-clockwise faces) except the
/// ground, a 1 m grid so vertex lighting has vertices to land on.
DemoScene make_demo_scene();

/// The demo's bake settings (small: a minute on two cores, not a production bake) and the save
/// options that write its crate's track; `overcast demo` and bench_play bake with these.
baker::BakeSettings demo_bake_settings();
baker::SaveOptions demo_save_options(const DemoScene& demo);

}  // namespace overcast::tools
