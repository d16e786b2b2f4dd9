# Google Benchmark executables, one per bench/bench_<name>.cpp. Results are ratios against a
# baseline measured in the same process (see bench/README.md).
foreach(name bench_baker bench_format bench_hybrid bench_occlusion bench_occlusion_record bench_probe_record
             bench_runtime bench_sh bench_streaming_scale bench_time_to_quality bench_vertex_luminance bench_visibility bench_vulkan)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE overcast::codec overcast::format overcast::baker
    overcast::runtime overcast::render overcast::scenes benchmark::benchmark embree Eigen3::Eigen PkgConfig::ZSTD PkgConfig::XXHASH overcast_test_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(OVERCAST_VULKAN)
    target_link_libraries(${name} PRIVATE overcast::vulkan)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()
# bench_baker bakes the scene of `overcast demo`, built in code, and the city district.
target_sources(bench_baker PRIVATE ${PROJECT_SOURCE_DIR}/tools/overcast/demo_scene.cpp)
target_include_directories(bench_baker PRIVATE ${PROJECT_SOURCE_DIR}/tools/overcast)
target_link_libraries(bench_baker PRIVATE overcast::scenes)
# bench_time_to_quality bakes the demo scene too.
target_sources(bench_time_to_quality PRIVATE ${PROJECT_SOURCE_DIR}/tools/overcast/demo_scene.cpp)
target_include_directories(bench_time_to_quality PRIVATE ${PROJECT_SOURCE_DIR}/tools/overcast)
# bench_play runs the engine loop of `overcast play` (tools_play.cpp) on the demo's bake.
if(OVERCAST_VULKAN)
  add_executable(bench_play bench_play.cpp ${PROJECT_SOURCE_DIR}/tools/overcast/demo_scene.cpp
    ${PROJECT_SOURCE_DIR}/tools/overcast/render_scene.cpp ${PROJECT_SOURCE_DIR}/tools/overcast/tools_play.cpp)
  target_link_libraries(bench_play PRIVATE overcast::codec overcast::format overcast::baker overcast::runtime
    overcast::render overcast::vulkan overcast_tools benchmark::benchmark overcast_test_warnings)
  target_include_directories(bench_play PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/overcast)
  set_target_properties(bench_play PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()
