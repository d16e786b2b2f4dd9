# The one command-line tool, build/bin/overcast, in two targets:
#  - overcast_tools (static library): the pieces of the tool that are not command-line glue and
#    that the tests and the fuzz targets link too: audit, budget, compare, convert, interchange,
#    json, memory, points, replay, svg (tools/overcast/tools_<domain>.{hpp,cpp}) and the shared
#    CLI helpers (cli_common: exit codes, error output, progress, option helpers);
#  - overcast (executable): main.cpp and one tools/overcast/cmd_<name>.cpp per subcommand, with
#    the scene and rendering helpers only the subcommands use.
# Sources are listed, not globbed: a new file is added here.
set(OVERCAST_TOOLS_SRC ${CMAKE_CURRENT_SOURCE_DIR}/overcast)
add_library(overcast_tools STATIC
  ${OVERCAST_TOOLS_SRC}/cli_common.cpp
  ${OVERCAST_TOOLS_SRC}/tools_audit.cpp
  ${OVERCAST_TOOLS_SRC}/tools_budget.cpp
  ${OVERCAST_TOOLS_SRC}/tools_compare.cpp
  ${OVERCAST_TOOLS_SRC}/tools_convert.cpp
  ${OVERCAST_TOOLS_SRC}/tools_interchange.cpp
  ${OVERCAST_TOOLS_SRC}/tools_json.cpp
  ${OVERCAST_TOOLS_SRC}/tools_memory.cpp
  ${OVERCAST_TOOLS_SRC}/tools_points.cpp
  ${OVERCAST_TOOLS_SRC}/tools_replay.cpp
  ${OVERCAST_TOOLS_SRC}/tools_svg.cpp)
target_include_directories(overcast_tools PUBLIC ${OVERCAST_TOOLS_SRC})
target_link_libraries(overcast_tools
  PUBLIC overcast::codec overcast::format overcast::runtime overcast_version
         CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE overcast_warnings)

add_executable(overcast
  ${OVERCAST_TOOLS_SRC}/main.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_audit.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_bake.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_compare.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_convert.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_demo.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_export.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_generate.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_merge.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_inspect.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_render.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_sample.cpp
  ${OVERCAST_TOOLS_SRC}/cmd_validate.cpp
  ${OVERCAST_TOOLS_SRC}/convert_gltf.cpp
  ${OVERCAST_TOOLS_SRC}/demo_render.cpp
  ${OVERCAST_TOOLS_SRC}/demo_scene.cpp
  ${OVERCAST_TOOLS_SRC}/render_scene.cpp)
# TinyGLTF comes first: libdraco carries its own, differently laid out copy of the tinygltf
# symbols, and the first library that provides them wins (see baker/CMakeLists.txt).
target_link_libraries(overcast PRIVATE
  TinyGLTF::TinyGLTF
  overcast_tools
  overcast::codec overcast::format overcast::baker overcast::scenes overcast::runtime overcast::render
  $<$<BOOL:${OVERCAST_VULKAN}>:overcast::vulkan>
  CLI11::CLI11 nlohmann_json::nlohmann_json overcast_warnings)
target_compile_definitions(overcast PRIVATE OVERCAST_HAVE_VULKAN=$<BOOL:${OVERCAST_VULKAN}>)
install(TARGETS overcast RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
