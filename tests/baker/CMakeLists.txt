# Tests of the baker module: add overcast_add_gtest(...) here.
