include(CMakePackageConfigHelpers)
# base (header-only Result) and the version header: what every component needs.
install(TARGETS overcast_version EXPORT overcast-base-targets)
install(FILES ${PROJECT_BINARY_DIR}/generated/overcast/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/overcast)
install(EXPORT overcast-base-targets NAMESPACE overcast:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/overcast)
get_property(OVERCAST_COMPONENTS GLOBAL PROPERTY OVERCAST_COMPONENTS)
configure_package_config_file(cmake/overcastConfig.cmake.in
  ${PROJECT_BINARY_DIR}/overcastConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/overcast)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/overcastConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/overcastConfig.cmake ${PROJECT_BINARY_DIR}/overcastConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/overcast)
