# codec: pure math and record encodings. No I/O, no allocation in the record paths.
overcast_add_module(NAME codec PUBLIC_LIBS glm::glm PRIVATE_LIBS Eigen3::Eigen)
