cmake_minimum_required(VERSION 3.25)
# A C11 program built against the installed package's C interface alone (component c): no C++
# compiler is enabled, so nothing of the C++ libraries can leak into the link.
project(overcast_c_consumer C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
find_package(overcast 0.1 CONFIG REQUIRED COMPONENTS c)
if(TARGET overcast::runtime)
  message(FATAL_ERROR "asked for the c component only, but overcast::runtime was loaded")
endif()
add_executable(c_consumer main.c)
target_compile_options(c_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(c_consumer PRIVATE overcast::c)
