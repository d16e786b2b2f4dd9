# Fuzz targets (tests/fuzz/README.md): one fuzz_<name>.cpp per parser of outside input, each
# defining LLVMFuzzerTestOneInput.
#  - OVERCAST_FUZZ=ON (clang 14, build-fuzz/, tools/fuzz.sh): real libFuzzer binaries; every
#    library is instrumented too (see the top-level CMakeLists.txt).
#  - otherwise (the ordinary GCC build): the same sources linked with standalone_main.cpp, and a
#    CTest test fuzz.<name> (label fuzz-regression) that replays the checked-in seed corpus
#    corpus/<name>/, the regression inputs regressions/<name>/ and the big generated ones
#    (gen_regressions.cpp). Every crash found becomes a file in regressions/<name>/.
set(FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(FUZZ_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(FUZZ_MANIFEST ${PROJECT_BINARY_DIR}/fuzz_targets.tsv)
file(WRITE ${FUZZ_MANIFEST} "# name\tbinary\tcorpus\tregressions\tgenerated\tmax_len\tdict\n")

# The parsers of the tool (tools/overcast) come from its library, overcast_tools
# (tools/CMakeLists.txt), the same objects the executable links.

# The regression inputs too big to check in, written at test time (and by tools/fuzz.sh).
add_executable(fuzz_gen_regressions gen_regressions.cpp)
target_link_libraries(fuzz_gen_regressions PRIVATE overcast::codec overcast::format overcast_test_warnings)
target_include_directories(fuzz_gen_regressions PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_test(NAME fuzz.generate_regressions COMMAND fuzz_gen_regressions ${FUZZ_GENERATED})
set_tests_properties(fuzz.generate_regressions PROPERTIES
  LABELS fuzz-regression FIXTURES_SETUP fuzz_generated TIMEOUT 120)

add_custom_target(fuzz_all)
add_dependencies(fuzz_all fuzz_gen_regressions)

# overcast_add_fuzz_target(NAME <name> LIBS <targets> [MAX_LEN <bytes>] [DICT <file>])
function(overcast_add_fuzz_target)
  cmake_parse_arguments(F "" "NAME;MAX_LEN;DICT" "LIBS" ${ARGN})
  set(target fuzz_${F_NAME})
  if(OVERCAST_FUZZ)
    add_executable(${target} fuzz_${F_NAME}.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} fuzz_${F_NAME}.cpp standalone_main.cpp)
  endif()
  target_include_directories(${target} PRIVATE ${FUZZ_DIR})
  target_link_libraries(${target} PRIVATE ${F_LIBS} overcast_test_warnings)
  add_dependencies(fuzz_all ${target})
  if(NOT F_MAX_LEN)
    set(F_MAX_LEN 4096)
  endif()
  set(dict "-")
  if(F_DICT)
    set(dict ${FUZZ_DIR}/${F_DICT})
  endif()
  set(corpus ${FUZZ_DIR}/corpus/${F_NAME})
  set(regressions ${FUZZ_DIR}/regressions/${F_NAME})
  if(NOT EXISTS ${corpus})
    message(FATAL_ERROR "fuzz target ${F_NAME} has no seed corpus (${corpus})")
  endif()
  file(APPEND ${FUZZ_MANIFEST}
    "${F_NAME}\t${PROJECT_BINARY_DIR}/bin/${target}\t${corpus}\t${regressions}\t${FUZZ_GENERATED}/${F_NAME}\t${F_MAX_LEN}\t${dict}\n")
  set(inputs ${corpus})
  if(EXISTS ${regressions})
    list(APPEND inputs ${regressions})
  endif()
  # gen_regressions.cpp writes only some targets' folders; the test passes the folder when it is
  # one of those (the list below must match what it writes).
  if(F_NAME IN_LIST OVERCAST_FUZZ_GENERATED_FOR)
    list(APPEND inputs ${FUZZ_GENERATED}/${F_NAME})
  endif()
  if(OVERCAST_FUZZ)
    # libFuzzer runs every input of the folders it is given, then fuzzes 0 times.
    add_test(NAME fuzz.${F_NAME} COMMAND ${target} -runs=0 -rss_limit_mb=4096 -max_len=1048576 ${inputs})
  else()
    add_test(NAME fuzz.${F_NAME} COMMAND ${target} ${inputs})
  endif()
  set_tests_properties(fuzz.${F_NAME} PROPERTIES LABELS fuzz-regression TIMEOUT 300
                       FIXTURES_REQUIRED fuzz_generated)
endfunction()
set(OVERCAST_FUZZ_GENERATED_FOR budget_json interchange_json probe_positions gltf container world)

# format: the container from memory, validate, read_bake (and the write-back of what was read).
overcast_add_fuzz_target(NAME container LIBS overcast::format PkgConfig::XXHASH MAX_LEN 65536)
# runtime: World::from_memory, streaming, queries, the atlas.
overcast_add_fuzz_target(NAME world LIBS overcast::runtime overcast::format PkgConfig::XXHASH MAX_LEN 65536)
# codec: the three record decoders.
overcast_add_fuzz_target(NAME probe_sh_record LIBS overcast::codec MAX_LEN 1024)
overcast_add_fuzz_target(NAME occlusion_record LIBS overcast::codec MAX_LEN 64)
overcast_add_fuzz_target(NAME vertex_luminance LIBS overcast::codec MAX_LEN 256)
# tools: interchange JSON and CSV, budget JSON, camera path CSV, sample points CSV.
overcast_add_fuzz_target(NAME interchange_json LIBS overcast_tools MAX_LEN 262144 DICT json.dict)
overcast_add_fuzz_target(NAME interchange_csv LIBS overcast_tools MAX_LEN 65536 DICT csv.dict)
overcast_add_fuzz_target(NAME budget_json LIBS overcast_tools MAX_LEN 262144 DICT json.dict)
overcast_add_fuzz_target(NAME camera_path LIBS overcast_tools MAX_LEN 16384 DICT csv.dict)
overcast_add_fuzz_target(NAME play_stats LIBS overcast_tools MAX_LEN 262144 DICT json.dict)
overcast_add_fuzz_target(NAME sample_points LIBS overcast_tools MAX_LEN 16384 DICT csv.dict)
# baker: --probes positions (JSON and CSV), glTF / GLB with Draco, the EXR sky.
overcast_add_fuzz_target(NAME probe_positions LIBS overcast::baker MAX_LEN 262144 DICT json.dict)
overcast_add_fuzz_target(NAME gltf LIBS overcast::baker MAX_LEN 262144 DICT gltf.dict)
overcast_add_fuzz_target(NAME sky_exr LIBS overcast::baker MAX_LEN 65536 DICT exr.dict)
# baker: shard files of a sharded bake (merge's input).
overcast_add_fuzz_target(NAME shard LIBS overcast::baker overcast::format MAX_LEN 65536)

# Writes the binary seed inputs of corpus/ (see make_corpus.cpp). Built with the tests, and a test
# runs it into the build tree and checks that every file it writes is the committed seed, byte for
# byte, so the generator cannot rot while the seeds stay checked in.
add_executable(fuzz_make_corpus make_corpus.cpp)
target_link_libraries(fuzz_make_corpus PRIVATE overcast::baker overcast::codec OpenEXR::OpenEXR overcast_test_warnings)
add_test(NAME fuzz.corpus_seeds_are_reproducible
  COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:fuzz_make_corpus>
          -DSAMPLE=${PROJECT_SOURCE_DIR}/samples/box_on_ground.gltf
          -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus -DOUT=${CMAKE_CURRENT_BINARY_DIR}/corpus_check
          -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_corpus.cmake)
set_tests_properties(fuzz.corpus_seeds_are_reproducible PROPERTIES LABELS fuzz-regression TIMEOUT 120)
