# The one command-line tool, build/bin/overcast, in two targets:
#  - overcast_tools (static library): the pieces of the tool that are not command-line glue and
#    that the tests, the fuzz targets and the Python module link too: audit (its report and GPU side
#    included), budget, compare, convert, interchange,
#    json, memory, points, camera paths, replay, report, svg (tools/overcast/tools_<domain>.{hpp,cpp}) and the shared
#    CLI helpers (cli_common: exit codes, error output, progress, option helpers);
#  - overcast (executable): main.cpp and one tools/overcast/cmd_<name>.cpp per subcommand, with
#    the scene and rendering helpers only the subcommands use.
# Sources are listed, not globbed: a new file is added here.
set(OVERCAST_TOOLS_SRC ${CMAKE_CURRENT_SOURCE_DIR}/overcast)
add_library(overcast_tools STATIC
  overcast/cli_common.cpp overcast/tools_audit.cpp overcast/tools_audit_report.cpp overcast/tools_budget.cpp
  overcast/tools_camera_path.cpp overcast/tools_gpu_audit.cpp overcast/tools_inspect.cpp
  overcast/tools_compare.cpp overcast/tools_convert.cpp overcast/tools_interchange.cpp
  overcast/tools_json.cpp overcast/tools_memory.cpp overcast/tools_points.cpp
  overcast/tools_replay.cpp overcast/tools_report.cpp overcast/tools_svg.cpp)
target_include_directories(overcast_tools PUBLIC ${OVERCAST_TOOLS_SRC})
target_link_libraries(overcast_tools
  PUBLIC overcast::codec overcast::format overcast::runtime overcast::render overcast_version
         CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE overcast_warnings)

add_executable(overcast
  overcast/main.cpp overcast/cmd_audit.cpp overcast/cmd_bake.cpp overcast/cmd_compare.cpp
  overcast/cmd_convert.cpp overcast/cmd_demo.cpp overcast/cmd_export.cpp overcast/cmd_generate.cpp
  overcast/cmd_merge.cpp overcast/cmd_inspect.cpp overcast/cmd_render.cpp overcast/cmd_report.cpp
  overcast/cmd_sample.cpp overcast/cmd_validate.cpp overcast/convert_gltf.cpp
  overcast/demo_render.cpp overcast/demo_scene.cpp overcast/render_scene.cpp overcast/cmd_play.cpp
  overcast/tools_play.cpp overcast/tools_video.cpp overcast/play_folder.cpp)
# TinyGLTF comes first: libdraco carries its own, differently laid out copy of the tinygltf
# symbols, and the first library that provides them wins (see baker/CMakeLists.txt).
target_link_libraries(overcast PRIVATE
  TinyGLTF::TinyGLTF
  overcast_tools
  overcast::codec overcast::format overcast::baker overcast::scenes overcast::runtime overcast::render
  overcast::backends
  CLI11::CLI11 nlohmann_json::nlohmann_json overcast_warnings)
install(TARGETS overcast RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
