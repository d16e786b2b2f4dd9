# baker: glTF in, Embree path tracing, shipping container out.
# TinyGLTF must come before draco: libdraco (transcoder build) carries its own, differently laid
# out copy of the tinygltf symbols, and the first library in link order wins symbol lookup.
overcast_add_module(NAME baker
  SOURCES
    src/animation.cpp
    src/bake.cpp
    src/bake_assemble.cpp
    src/estimate.cpp
    src/gltf_accessor.cpp
    src/gltf_convert.cpp
    src/gltf_draco.cpp
    src/gltf_lights.cpp
    src/gltf_material.cpp
    src/gltf_load.cpp
    src/gltf_save.cpp
    src/lights.cpp
    src/probe_file.cpp
    src/reference.cpp
    src/scene.cpp
    src/shard.cpp
    src/sky.cpp
    src/tracer.cpp
  DEPENDS codec format
  PRIVATE_LIBS TinyGLTF::TinyGLTF embree draco::draco meshoptimizer::meshoptimizer OpenEXR::OpenEXR PkgConfig::STB
               PkgConfig::XXHASH nlohmann_json::nlohmann_json Threads::Threads)
