# shm/: zero-copy shared-memory frame transport (region, frame pool, rings, seqlock, telemetry).
# Hot-path rules apply to loan/publish/take/release and every ring operation.
file(GLOB_RECURSE SHM_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(dartcatch_shm STATIC ${SHM_SOURCES})
target_include_directories(dartcatch_shm PUBLIC include PRIVATE src)
target_link_libraries(dartcatch_shm PUBLIC dartcatch_drivers PRIVATE dartcatch_warnings)
target_compile_options(dartcatch_shm PRIVATE -fno-exceptions)

# The benchmark compares against boost::lockfree::spsc_queue; it is only built when Boost is there.
find_package(Boost 1.74 QUIET)
if(Boost_FOUND)
  add_executable(bench_shm bench/bench_shm.cpp)
  target_link_libraries(bench_shm PRIVATE dartcatch_shm Boost::headers dartcatch_warnings)
else()
  message(STATUS "Boost not found: bench_shm is not built (deploy/install-deps.sh installs it)")
endif()
