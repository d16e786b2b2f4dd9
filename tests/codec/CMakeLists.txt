set(CODEC_TEST_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/nnls_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/occlusion_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/probe_record_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sf_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sh_basis_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sh_dering_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sh_dominant_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sh_ops_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/vertex_luminance_test.cpp)
overcast_add_gtest(NAME codec_tests SOURCES ${CODEC_TEST_SOURCES} LIBS overcast::codec)
