# Project-level checks: the dependency rule between modules, and the installed CMake package.
add_test(NAME project.layering
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
set_tests_properties(project.layering PROPERTIES LABELS unit)
# The runtime README's engine loop is the one the installed-package consumer below builds and runs.
add_test(NAME project.runtime_readme_loop
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_loop.cmake)
set_tests_properties(project.runtime_readme_loop PROPERTIES LABELS unit)

# A sanitizer build installs instrumented libraries: the consumer must link the same runtimes.
set(consumer_flags "")
if(OVERCAST_SANITIZE)
  set(consumer_flags "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined"
                     "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
elseif(OVERCAST_TSAN)
  set(consumer_flags "-DCMAKE_CXX_FLAGS=-fsanitize=thread" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread")
endif()
add_test(NAME project.install_consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/install_consumer
          ${consumer_flags})
set_tests_properties(project.install_consumer PROPERTIES LABELS unit TIMEOUT 600)

# overcast included by a parent project with add_subdirectory: it keeps the parent's build type and
# output folders and builds no tests or benchmarks of its own (configure only).
add_test(NAME project.subproject
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/parent -B ${CMAKE_CURRENT_BINARY_DIR}/parent -G Ninja
          -DOVERCAST_SOURCE=${PROJECT_SOURCE_DIR} -DOVERCAST_VULKAN=${OVERCAST_VULKAN})
set_tests_properties(project.subproject PROPERTIES LABELS unit TIMEOUT 300)

# The C interface from outside (capi/): a C11 program built against the installed package's c
# component and Python's ctypes give `overcast sample`'s numbers (tests/project/c_consumer.sh).
set(c_consumer_flags "")
set(c_consumer_env "")
if(OVERCAST_SANITIZE)
  set(c_consumer_flags "-DCMAKE_C_FLAGS=-fsanitize=address,undefined" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
  # Python is not instrumented: the sanitizer runtime is loaded first, and Python's own
  # allocations at exit are not this library's leaks.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(c_consumer_env "OVERCAST_PRELOAD=${asan_lib}" "ASAN_OPTIONS=detect_leaks=0")
elseif(OVERCAST_TSAN)
  set(c_consumer_flags "-DCMAKE_C_FLAGS=-fsanitize=thread" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread")
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libtsan.so OUTPUT_VARIABLE tsan_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(c_consumer_env "OVERCAST_PRELOAD=${tsan_lib}")
endif()
add_test(NAME project.c_consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/c_consumer.sh ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/c_consumer ${CMAKE_CURRENT_BINARY_DIR}/c_consumer ${c_consumer_flags})
set_tests_properties(project.c_consumer PROPERTIES LABELS unit TIMEOUT 600)
if(c_consumer_env)
  set_tests_properties(project.c_consumer PROPERTIES ENVIRONMENT "${c_consumer_env}")
endif()

# The README's tour is a script (tools/tour.sh): its commands are the README's, in order, and it
# runs from start to end on files it makes (it renders with Vulkan, so only in a Vulkan build).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME project.readme_tour_lines
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_tour.py ${PROJECT_SOURCE_DIR}/README.md
          ${PROJECT_SOURCE_DIR}/tools/tour.sh)
set_tests_properties(project.readme_tour_lines PROPERTIES LABELS unit)
if(OVERCAST_VULKAN)
  add_test(NAME project.readme_tour
    COMMAND bash ${PROJECT_SOURCE_DIR}/tools/tour.sh ${PROJECT_BINARY_DIR}/bin/overcast ${CMAKE_CURRENT_BINARY_DIR}/tour)
  set_tests_properties(project.readme_tour PROPERTIES LABELS "unit;vulkan" TIMEOUT 600)
endif()
