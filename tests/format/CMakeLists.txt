# Tests of the format module: add overcast_add_gtest(...) here.
