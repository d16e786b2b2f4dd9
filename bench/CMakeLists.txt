# Google Benchmark executables, one per bench/bench_<name>.cpp. Results are ratios against a
# baseline measured in the same process (see bench/README.md).
set(OVERCAST_BENCH_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_baker.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_format.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_hybrid.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_occlusion.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_occlusion_record.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_probe_record.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_runtime.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_sh.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_streaming_scale.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_vertex_luminance.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_visibility.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_vulkan.cpp)
foreach(src IN LISTS OVERCAST_BENCH_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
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
