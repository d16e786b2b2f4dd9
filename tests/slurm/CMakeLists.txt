# The sharded bake on a private single-node Slurm cluster (slurm_bake_test.sh): label "slurm".
# It skips (77) without slurm-wlm/munge, and fails instead when OVERCAST_REQUIRE_SLURM=1, which
# tools/test.sh sets so CI cannot pass without running it.
add_test(NAME slurm.sharded_bake
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_bake_test.sh ${PROJECT_BINARY_DIR}/bin/overcast
          ${CMAKE_CURRENT_BINARY_DIR}/work ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm.sharded_bake PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
