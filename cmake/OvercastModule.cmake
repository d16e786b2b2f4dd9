# overcast_add_module(NAME <name> SOURCES <src/...cpp> [DEPENDS <overcast modules>] [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
#
# Creates the static library overcast_<name> (alias overcast::<name>), with public headers in
# <name>/include/overcast/<name>/ and private code in <name>/src/. The dependency rule
#   codec <- format <- baker <- scenes, runtime <- render <- vulkan <- backends <- tools
# is enforced here: a module may only depend on the modules listed for it below. Every module
# links base (header-only: the Result/Error shape, base/include/overcast/base/result.hpp).
set(OVERCAST_ALLOWED_DEPS_codec "")
set(OVERCAST_ALLOWED_DEPS_format "codec")
set(OVERCAST_ALLOWED_DEPS_baker "codec;format")
set(OVERCAST_ALLOWED_DEPS_runtime "codec;format")
set(OVERCAST_ALLOWED_DEPS_scenes "codec;format;baker")
set(OVERCAST_ALLOWED_DEPS_render "codec;format;runtime")
set(OVERCAST_ALLOWED_DEPS_vulkan "codec;format;runtime;render")
set(OVERCAST_ALLOWED_DEPS_backends "codec;format;runtime;render;vulkan")
set(OVERCAST_ALLOWED_DEPS_cli "codec;format;baker;scenes;runtime;render;vulkan;backends")

function(overcast_add_module)
  cmake_parse_arguments(M "" "NAME;DIR" "SOURCES;DEPENDS;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  if(NOT DEFINED OVERCAST_ALLOWED_DEPS_${M_NAME})
    message(FATAL_ERROR "overcast: unknown module '${M_NAME}'")
  endif()
  foreach(dep IN LISTS M_DEPENDS)
    if(NOT dep IN_LIST OVERCAST_ALLOWED_DEPS_${M_NAME})
      message(FATAL_ERROR "overcast: module '${M_NAME}' may not depend on '${dep}' "
                          "(allowed: ${OVERCAST_ALLOWED_DEPS_${M_NAME}})")
    endif()
  endforeach()
  if(NOT M_DIR)
    set(M_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
  if(NOT M_SOURCES)
    # Listed, not globbed: a new file is added to the module's CMakeLists.txt.
    message(FATAL_ERROR "overcast: module '${M_NAME}' lists no SOURCES")
  endif()
  set(target overcast_${M_NAME})
  add_library(${target} STATIC ${M_SOURCES})
  add_library(overcast::${M_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${M_NAME} OUTPUT_NAME overcast_${M_NAME})
  target_include_directories(${target}
    PUBLIC $<BUILD_INTERFACE:${M_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${M_DIR}/src)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set(dep_targets "")
  foreach(dep IN LISTS M_DEPENDS)
    list(APPEND dep_targets overcast::${dep})
  endforeach()
  target_link_libraries(${target}
    PUBLIC overcast::base ${dep_targets} ${M_PUBLIC_LIBS} overcast_version
    PRIVATE $<BUILD_INTERFACE:overcast_warnings> ${M_PRIVATE_LIBS})
  if(EXISTS ${M_DIR}/include)
    install(DIRECTORY ${M_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
  # One export set per module: the package's components (cmake/overcastConfig.cmake.in), so a
  # consumer of one module needs only that module's third-party dependencies.
  install(TARGETS ${target} EXPORT overcast-${M_NAME}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT overcast-${M_NAME}-targets NAMESPACE overcast::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/overcast)
  set_property(GLOBAL APPEND PROPERTY OVERCAST_COMPONENTS ${M_NAME})
endfunction()
