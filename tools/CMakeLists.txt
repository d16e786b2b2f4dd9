# The one command-line tool, build/bin/overcast. Each subcommand lives in its own
# tools/overcast/cmd_<name>.cpp; shared CLI helpers in tools/overcast/cli_*.{hpp,cpp}.
file(GLOB OVERCAST_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/overcast/*.cpp)
add_executable(overcast ${OVERCAST_CLI_SOURCES})
target_include_directories(overcast PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/overcast)
# TinyGLTF comes first: libdraco carries its own, differently laid out copy of the tinygltf
# symbols, and the first library that provides them wins (see baker/CMakeLists.txt).
target_link_libraries(overcast PRIVATE
  TinyGLTF::TinyGLTF
  overcast::codec overcast::format overcast::baker overcast::runtime overcast::render
  $<$<BOOL:${OVERCAST_VULKAN}>:overcast::vulkan>
  CLI11::CLI11 nlohmann_json::nlohmann_json overcast_warnings)
target_compile_definitions(overcast PRIVATE OVERCAST_HAVE_VULKAN=$<BOOL:${OVERCAST_VULKAN}>)
install(TARGETS overcast RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
