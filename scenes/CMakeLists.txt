# scenes: procedural levels built in code (baker::Scene), for benches, tests and figures.
overcast_add_module(NAME scenes DEPENDS baker SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/city.cpp)
