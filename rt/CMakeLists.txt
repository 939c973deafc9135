# rt/: the per-frame pipeline stages (detector, estimator, tracker). Hot-path rules apply:
# no allocation, no exceptions, no blocking after construction.
file(GLOB_RECURSE RT_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(dartcatch_rt STATIC ${RT_SOURCES})
target_include_directories(dartcatch_rt PUBLIC include PRIVATE src)
target_link_libraries(dartcatch_rt PUBLIC dartcatch_drivers Eigen3::Eigen PRIVATE dartcatch_warnings)
# The hot path has no exceptions, and the compiler enforces it: a throw in rt/ does not build.
target_compile_options(dartcatch_rt PRIVATE -fno-exceptions)

add_subdirectory(bench)
