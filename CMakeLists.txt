cmake_minimum_required(VERSION 3.25)
project(dartcatch VERSION 0.1.0 LANGUAGES CXX)

# C++23 for std::expected (libstdc++ 12 ships it); the code is otherwise C++20.
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DARTCATCH_WERROR "Treat warnings as errors" ON)
option(DARTCATCH_BUILD_TESTS "Build the test suite" ON)

add_library(dartcatch_warnings INTERFACE)
# -Wno-restrict: GCC 12 at -O3 reports impossible overlaps inside std::string's operator+
# (GCC bug 105651), which would fail the release build on correct code.
target_compile_options(dartcatch_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -Wno-restrict $<$<BOOL:${DARTCATCH_WERROR}>:-Werror>)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Before the folders: rt/bench registers its smoke test with ctest.
if(DARTCATCH_BUILD_TESTS)
  enable_testing()
endif()

# One-way layering: drivers -> (shm) -> rt -> tools. Each folder is one library target.
add_subdirectory(drivers)
# Beside drivers/: the USB trigger controller's protocol, host driver and device emulator.
add_subdirectory(firmware_host)
add_subdirectory(shm)
add_subdirectory(rt)
add_subdirectory(tools)

if(DARTCATCH_BUILD_TESTS)
  add_subdirectory(tests)
endif()
