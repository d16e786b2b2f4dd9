# format: the versioned .ovc container (spec/container.md).
overcast_add_module(NAME format DEPENDS codec PRIVATE_LIBS PkgConfig::ZSTD PkgConfig::XXHASH)
