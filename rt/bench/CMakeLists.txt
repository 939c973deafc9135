# bench_detector (issue 4): the detector against OpenCV and the memory floor, on simulator frames.
# Built by default, so the default build needs OpenCV's core and imgproc (deploy/install-deps.sh).
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)  # FindOpenCV.cmake: why there
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)

add_executable(bench_detector bench_detector.cpp bench_frames.cpp memory_floor.cpp opencv_pipeline.cpp)
# OpenCV's imported targets put its headers on the system include path, so -Werror does not
# judge them.
target_link_libraries(bench_detector PRIVATE dartcatch_rt opencv_core opencv_imgproc dartcatch_warnings)

if(DARTCATCH_BUILD_TESTS)
  # A smoke run: the program works end to end and writes the keys issue 4 asks for. No timing
  # is asserted.
  add_test(NAME bench_detector_json
           COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:bench_detector>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bench_detector_smoke.json
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bench_json.cmake)
  set_tests_properties(bench_detector_json PROPERTIES LABELS unit TIMEOUT 60)
endif()
