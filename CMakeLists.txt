cmake_minimum_required(VERSION 3.25)
project(overcast VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Baked ambient lighting: bake, encode, audit, stream")

# Our language level for our own targets (a parent project including overcast with
# add_subdirectory or FetchContent keeps its own settings for its targets).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Project-wide choices only when overcast is the top-level project: a parent decides its own build
# type, output folders and compile database, and builds our tests and benchmarks only if asked.
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
  endif()
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
endif()

option(OVERCAST_WERROR "Treat warnings as errors" OFF)
option(OVERCAST_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OVERCAST_TSAN "Build with ThreadSanitizer" OFF)
option(OVERCAST_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(OVERCAST_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(OVERCAST_VULKAN "Build the Vulkan shading backend" ON)
option(OVERCAST_FUZZ "Build tests/fuzz as libFuzzer binaries (clang; every target instrumented, with ASan+UBSan)" OFF)
# The Python module (python/): on by default where overcast is the project and the build is not
# for ThreadSanitizer or fuzzing (neither loads into an uninstrumented Python).
set(python_default OFF)
if(PROJECT_IS_TOP_LEVEL AND NOT OVERCAST_TSAN AND NOT OVERCAST_FUZZ)
  set(python_default ON)
endif()
option(OVERCAST_PYTHON "Build the Python module (pybind11, NumPy)" ${python_default})
# The system interpreter, where Debian's pybind11, NumPy and pytest are (and the one Blender
# embeds), rather than the first python3 on PATH; -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter for the module and the tests")
endif()

# Warnings for our own targets only (third-party headers are included as SYSTEM).
set(OVERCAST_WARNING_FLAGS
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(OVERCAST_WERROR)
  list(APPEND OVERCAST_WARNING_FLAGS -Werror)
endif()
if(OVERCAST_SANITIZE OR OVERCAST_TSAN)
  # GCC 12's flow analysis under sanitizer instrumentation reports -Wmaybe-uninitialized inside
  # libstdc++ (std::regex, std::function) where nothing is uninitialized; the plain build keeps it.
  list(APPEND OVERCAST_WARNING_FLAGS -Wno-maybe-uninitialized)
endif()
add_library(overcast_warnings INTERFACE)
target_compile_options(overcast_warnings INTERFACE ${OVERCAST_WARNING_FLAGS})
# Tests and benchmarks: the same, without the float/int conversion noise of test arithmetic.
add_library(overcast_test_warnings INTERFACE)
target_compile_options(overcast_test_warnings INTERFACE
  ${OVERCAST_WARNING_FLAGS} -Wno-conversion -Wno-double-promotion)

# Sanitizers and fuzzing instrumentation, as usage requirements of our own targets (every module,
# tool, test and benchmark links one of the two warning targets above), not project-wide options:
# a parent project's targets and third-party code built beside us are left alone.
add_library(overcast_sanitizers INTERFACE)
if(OVERCAST_FUZZ)
  # tools/fuzz.sh configures build-fuzz/ with clang 14. Every library of ours gets the coverage
  # instrumentation libFuzzer steers by and the sanitizers; only the fuzz targets link libFuzzer.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "OVERCAST_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(OVERCAST_SANITIZE OR OVERCAST_TSAN)
    message(FATAL_ERROR "OVERCAST_FUZZ brings its own sanitizers: leave OVERCAST_SANITIZE and OVERCAST_TSAN off")
  endif()
  target_compile_options(overcast_sanitizers INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(overcast_sanitizers INTERFACE -fsanitize=address,undefined)
elseif(OVERCAST_SANITIZE)
  target_compile_options(overcast_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(overcast_sanitizers INTERFACE -fsanitize=address,undefined)
elseif(OVERCAST_TSAN)
  target_compile_options(overcast_sanitizers INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(overcast_sanitizers INTERFACE -fsanitize=thread)
endif()
target_link_libraries(overcast_warnings INTERFACE overcast_sanitizers)
target_link_libraries(overcast_test_warnings INTERFACE overcast_sanitizers)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(OvercastDependencies)
include(OvercastModule)

# Generated version header shared by all modules.
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/overcast/version.hpp @ONLY)
add_library(overcast_version INTERFACE)
target_include_directories(overcast_version INTERFACE
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# Dependency rule: base <- codec <- format <- baker <- scenes, runtime <- render <- vulkan <- tools.
# The Vulkan backend lives in render/vulkan (added by render/CMakeLists.txt with OVERCAST_VULKAN).
# tests/ has a folder of each module's tests by the same name (vulkan's: tests/render/vulkan).
set(OVERCAST_MODULES base codec format baker scenes runtime render)
foreach(module IN LISTS OVERCAST_MODULES)
  add_subdirectory(${module})
endforeach()
add_subdirectory(capi)
add_subdirectory(tools)
if(OVERCAST_PYTHON)
  add_subdirectory(python)
  add_subdirectory(blender)
endif()

if(OVERCAST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OVERCAST_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(OvercastInstall)
