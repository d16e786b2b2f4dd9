# The Python module's tests (python/), run with pytest from Debian's python3-pytest against the
# module as built (build/python) and the CLI beside it: each file is one CTest test. A skipped
# test fails here (conftest.py), as a skip is never read as a pass.
set(python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "OVERCAST_BIN=$<TARGET_FILE:overcast>"
               "OVERCAST_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1")
if(OVERCAST_SANITIZE)
  # Python is not instrumented: the sanitizer runtime is loaded first, and the interpreter's own
  # allocations at exit are not this module's leaks.
  # libstdc++ is preloaded with it: loaded later (with the module), ASan's __cxa_throw interceptor
  # would find no real __cxa_throw and abort on the module's first exception.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so.6 OUTPUT_VARIABLE stdcxx_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(asan_lib "${asan_lib}:${stdcxx_lib}")
  list(APPEND python_env "LD_PRELOAD=${asan_lib}" "ASAN_OPTIONS=detect_leaks=0")
endif()
foreach(name cli_parity records errors bake_control readme terrain)
  add_test(NAME python.${name}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(python.${name} PROPERTIES LABELS "unit;python" TIMEOUT 600 ENVIRONMENT "${python_env}")
endforeach()

# After `cmake --install --component python`, the system Python imports the package and it works.
add_test(NAME python.install
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install.sh ${PROJECT_BINARY_DIR} ${Python3_EXECUTABLE}
          ${OVERCAST_PYTHON_INSTALL_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install)
set_tests_properties(python.install PROPERTIES LABELS "unit;python" TIMEOUT 300)
if(OVERCAST_SANITIZE)
  set_tests_properties(python.install PROPERTIES ENVIRONMENT "LD_PRELOAD=${asan_lib};ASAN_OPTIONS=detect_leaks=0")
endif()
