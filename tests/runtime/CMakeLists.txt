# Tests of the runtime module: add overcast_add_gtest(...) here.
