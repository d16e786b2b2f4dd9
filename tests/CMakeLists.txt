# Tests. Labels: every default test is fast enough for CI; long fuzz/soak runs carry the label
# "long" and are excluded by tools/test.sh (run them with: ctest -L long).
include(GoogleTest)

# The test executables whose tests carry the label "tsan": the ThreadSanitizer stage
# (OVERCAST_TSAN=1 tools/test.sh) builds this target alone, not the whole tree, and runs -L tsan.
add_custom_target(overcast_tsan_tests)

# overcast_add_gtest(NAME <name> SOURCES <files> [LIBS <targets>] [LABELS <labels>])
function(overcast_add_gtest)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main overcast_test_warnings)
  target_compile_definitions(${T_NAME} PRIVATE
    OVERCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" OVERCAST_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  # gtest_discover_tests flattens a list-valued LABELS property, so set the labels from a CTest
  # include file that runs after discovery (it sees ${T_NAME}_TESTS).
  set(label_file ${CMAKE_CURRENT_BINARY_DIR}/${T_NAME}_labels.cmake)
  file(WRITE ${label_file}
    "if(DEFINED ${T_NAME}_TESTS)\n"
    "  set_tests_properties(\${${T_NAME}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${label_file})
  if("tsan" IN_LIST T_LABELS)
    add_dependencies(overcast_tsan_tests ${T_NAME})
  endif()
endfunction()

# One folder of tests per module (the top-level CMakeLists.txt's OVERCAST_MODULES), then the
# tests across modules.
foreach(module IN LISTS OVERCAST_MODULES)
  add_subdirectory(${module})
endforeach()
add_subdirectory(quality)
add_subdirectory(cli)
add_subdirectory(slurm)
add_subdirectory(project)
if(OVERCAST_PYTHON)
  add_subdirectory(python)
  add_subdirectory(blender)
endif()
add_subdirectory(fuzz)
