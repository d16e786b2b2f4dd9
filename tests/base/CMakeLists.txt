# base/result.hpp and the error codes of every module.
overcast_add_gtest(NAME base_result_test SOURCES result_test.cpp
  LIBS overcast::base overcast::format overcast::runtime overcast::render)
