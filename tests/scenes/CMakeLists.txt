# Tests of the scenes module (procedural levels).
overcast_add_gtest(NAME scenes_tests SOURCES city_test.cpp LIBS overcast::scenes overcast::baker)
