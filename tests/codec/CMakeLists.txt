overcast_add_gtest(NAME codec_tests
  SOURCES nnls_test.cpp occlusion_test.cpp probe_record_test.cpp sf_test.cpp sh_basis_test.cpp sh_dering_test.cpp
          sh_dominant_test.cpp sh_ops_test.cpp vertex_luminance_test.cpp
  LIBS overcast::codec)
target_include_directories(codec_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
