# Tests of the vulkan module: add overcast_add_gtest(...) here.
