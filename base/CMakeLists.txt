# base: the one Result/Error shape every module returns (base/include/overcast/base/result.hpp).
# Header-only and below codec: every module may use it.
add_library(overcast_base INTERFACE)
add_library(overcast::base ALIAS overcast_base)
set_target_properties(overcast_base PROPERTIES EXPORT_NAME base)
target_include_directories(overcast_base INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(overcast_base INTERFACE cxx_std_20)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS overcast_base EXPORT overcast-base-targets)
