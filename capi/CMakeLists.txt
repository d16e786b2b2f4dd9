# capi: the C interface to the runtime, a shared library (libovercast_c) for C programs, other
# languages' FFI (C#, Rust, Python ctypes) and plug-in ABIs. Its only public header is C
# (include/overcast/capi/overcast.h); the runtime, format and codec are linked in privately, so a
# consumer needs no C++ dependency (find_package(overcast CONFIG COMPONENTS c)).
foreach(t overcast_codec overcast_format overcast_runtime)
  set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
add_library(overcast_c SHARED src/overcast_c.cpp)
add_library(overcast::c ALIAS overcast_c)
set_target_properties(overcast_c PROPERTIES EXPORT_NAME c OUTPUT_NAME overcast_c
  VERSION ${PROJECT_VERSION} SOVERSION 1
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(overcast_c PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(overcast_c PRIVATE overcast::runtime overcast_warnings)
# Only ovc_* leaves the library (the static C++ libraries inside keep their symbols to themselves).
target_link_options(overcast_c PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/overcast_c.map")
set_property(TARGET overcast_c APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/overcast_c.map)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS overcast_c EXPORT overcast-c-targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT overcast-c-targets NAMESPACE overcast:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/overcast)
set_property(GLOBAL APPEND PROPERTY OVERCAST_COMPONENTS c)
