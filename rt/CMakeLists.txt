# rt/: the per-frame pipeline stages (detector, estimator, tracker). Hot-path rules apply:
# no allocation, no exceptions, no blocking after construction.
file(GLOB_RECURSE RT_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(dartcatch_rt STATIC ${RT_SOURCES})
target_include_directories(dartcatch_rt PUBLIC include PRIVATE src)
target_link_libraries(dartcatch_rt PUBLIC dartcatch_drivers dartcatch_shm Eigen3::Eigen PRIVATE dartcatch_warnings)
# The hot path has no exceptions, and the compiler enforces it: a throw in rt/ does not build.
target_compile_options(dartcatch_rt PRIVATE -fno-exceptions)

# The detector's SIMD row kernels: each file is compiled for its instruction set only, and the
# level is chosen at run time (kernel_level.cpp), so the binary runs on any x86-64 CPU.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(src/detector/row_kernels_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mbmi2;-mpopcnt")
  set_source_files_properties(src/detector/row_kernels_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl;-mbmi2;-mpopcnt")
  target_compile_definitions(dartcatch_rt PRIVATE DARTCATCH_HAVE_AVX2 DARTCATCH_HAVE_AVX512)
else()
  list(FILTER RT_SOURCES EXCLUDE REGEX "row_kernels_avx")
  set_property(TARGET dartcatch_rt PROPERTY SOURCES ${RT_SOURCES})
endif()

add_subdirectory(bench)
