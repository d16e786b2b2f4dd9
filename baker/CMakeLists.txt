# baker: glTF in, Embree path tracing, shipping container out.
overcast_add_module(NAME baker DEPENDS codec format
  PRIVATE_LIBS embree draco::draco OpenEXR::OpenEXR TinyGLTF::TinyGLTF PkgConfig::STB
               PkgConfig::XXHASH nlohmann_json::nlohmann_json Threads::Threads)
