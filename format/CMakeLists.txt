# format: the versioned .ovc container (spec/container.md).
# nlohmann_json is header-only and used privately (metadata check), so it stays out of the export.
overcast_add_module(NAME format DEPENDS codec
  PRIVATE_LIBS PkgConfig::ZSTD PkgConfig::XXHASH $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
