# Tests of the cli module: add overcast_add_gtest(...) here.
