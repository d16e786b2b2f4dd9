# runtime: what an engine links. Streaming pool, probe lighting, CPU reference shading.
overcast_add_module(NAME runtime
  SOURCES
    src/atlas.cpp
    src/hybrid.cpp
    src/probe_index.cpp
    src/probe_weights.cpp
    src/shading.cpp
    src/status.cpp
    src/streaming.cpp
    src/surroundings.cpp
    src/world.cpp
  DEPENDS codec format PUBLIC_LIBS Threads::Threads)
