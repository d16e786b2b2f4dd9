# codec: pure math and record encodings. No I/O, no allocation in the record paths.
overcast_add_module(NAME codec
  SOURCES
    src/nnls.cpp
    src/occlusion.cpp
    src/occlusion_fit.cpp
    src/probe_record.cpp
    src/probe_record_error.cpp
    src/sh.cpp
    src/sh_dering.cpp
    src/sh_dominant.cpp
    src/sh_ops.cpp
    src/spherical_fibonacci.cpp
    src/vertex_luminance.cpp
  PUBLIC_LIBS glm::glm PRIVATE_LIBS Eigen3::Eigen)
