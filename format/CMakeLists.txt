# format: the versioned .ovc container (spec/container.md).
# nlohmann_json is header-only and used privately (metadata check and reading), so it stays out of
# the export.
overcast_add_module(NAME format
  SOURCES
    src/container.cpp
    src/csv.cpp
    src/json_depth.cpp
    src/lighting.cpp
    src/lighting_checks.cpp
    src/metadata.cpp
    src/names.cpp
    src/parse.cpp
    src/validate.cpp
    src/writer.cpp
    src/zstd_section.cpp
  DEPENDS codec
  PRIVATE_LIBS PkgConfig::ZSTD PkgConfig::XXHASH $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
