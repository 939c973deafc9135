# One test executable per source file; the folder is the ctest label (what the test needs):
#   unit/  pure logic, no files beyond a temp dir     sim/  runs the scene simulator
#   live/  runs the live pipeline in real time: alone (RUN_SERIAL), so other tests do not
#          compete for the two cores and turn its deadlines into drops
#   hil/  the live pipeline driven by recorded trigger logs (replayed timing); real time: RUN_SERIAL
#   network/  real GigE Vision over loopback: Aravis's camera simulator in a private network
#          namespace each test process makes for itself; real time too, so also RUN_SERIAL
find_package(GTest REQUIRED)
include(GoogleTest)

# Where the tests find the source tree's data (support/source_tree.hpp.in says why).
configure_file(support/source_tree.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/source_tree.hpp @ONLY)
set(DARTCATCH_TEST_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)

foreach(label unit sim live hil network)
  file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${label}/*_test.cpp)
  foreach(src ${TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE support ${DARTCATCH_TEST_GENERATED})
    target_link_libraries(${name} PRIVATE dartcatch_tools dartcatch_shm GTest::gtest_main dartcatch_warnings)
    # support/allocation_counter.hpp replaces operator new and delete together (malloc/free);
    # GCC cannot see that once it inlines them and reports a mismatch (seen at -O1 in asan).
    target_compile_options(${name} PRIVATE -Wno-mismatched-new-delete)
    if(label STREQUAL "live" OR label STREQUAL "hil" OR label STREQUAL "network")
      gtest_discover_tests(${name} PROPERTIES LABELS ${label} RUN_SERIAL TRUE TIMEOUT 300 DISCOVERY_TIMEOUT 60)
    else()
      gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endforeach()

# The USB trigger controller's protocol core and clock-sync fit (firmware_host/, issue 8).
foreach(name trigger_protocol_test trigger_device_core_test clock_sync_fit_test)
  target_link_libraries(${name} PRIVATE dartcatch_firmware_host)
endforeach()

add_test(NAME layering COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh)
set_tests_properties(layering PROPERTIES LABELS unit)

# vm/: tests that need kernel features this machine lacks (SocketCAN now; GPIO and USB later).
# Their binaries are built here and run inside a QEMU VM with Debian's kernel by
# tests/vm/run-vm-tests.sh, one ctest test per group (label vm; docs/kernel-vm-tests.md).
add_executable(vm_can_test vm/can/vm_can_test.cpp)
target_include_directories(vm_can_test PRIVATE support ${DARTCATCH_TEST_GENERATED})
# rt and shm too: one test puts the sink's stamps into a segment for `dartcatch latency`.
target_link_libraries(vm_can_test PRIVATE dartcatch_drivers dartcatch_rt dartcatch_shm GTest::gtest_main dartcatch_warnings)
add_test(NAME vm_can COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vm/run-vm-tests.sh --build ${CMAKE_BINARY_DIR} can)
# Alone: the emulated VM takes a whole core, and its timings should not be squeezed further.
set_tests_properties(vm_can PROPERTIES LABELS vm RUN_SERIAL TRUE TIMEOUT 900)
# The GPIO trigger source on gpio-sim chips (group gpio; its prepare step builds gpio-sim.ko).
add_executable(vm_gpio_test vm/gpio/vm_gpio_test.cpp)
target_include_directories(vm_gpio_test PRIVATE vm)
target_link_libraries(vm_gpio_test PRIVATE dartcatch_drivers GTest::gtest_main dartcatch_warnings)
add_test(NAME vm_gpio COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vm/run-vm-tests.sh --build ${CMAKE_BINARY_DIR} gpio)
set_tests_properties(vm_gpio PROPERTIES LABELS vm RUN_SERIAL TRUE TIMEOUT 900)

# USB trigger controller (firmware_host/): the libusb driver against the FunctionFS emulator on
# dummy_hcd (tests/vm/groups/usb).
add_executable(vm_usb_test vm/usb/vm_usb_test.cpp)
target_link_libraries(vm_usb_test PRIVATE dartcatch_firmware_host PkgConfig::LIBUSB GTest::gtest_main dartcatch_warnings)
add_dependencies(vm_usb_test dartcatch-trigger-emulator)
add_test(NAME vm_usb COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vm/run-vm-tests.sh --build ${CMAKE_BINARY_DIR} usb)
set_tests_properties(vm_usb PROPERTIES LABELS vm RUN_SERIAL TRUE TIMEOUT 900)

# The command itself over GigE (network/fake_gige_run_test.cpp runs the built binary).
target_compile_definitions(fake_gige_run_test PRIVATE DARTCATCH_BINARY="$<TARGET_FILE:dartcatch>")
add_dependencies(fake_gige_run_test dartcatch)
target_compile_definitions(trigger_command_test PRIVATE DARTCATCH_BINARY="$<TARGET_FILE:dartcatch>")
add_dependencies(trigger_command_test dartcatch)
target_compile_definitions(latency_profiler_test PRIVATE DARTCATCH_BINARY="$<TARGET_FILE:dartcatch>")
add_dependencies(latency_profiler_test dartcatch)
