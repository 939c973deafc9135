# firmware_host/: the USB trigger controller (issue 8, docs/trigger-usb-protocol.md).
# Beside drivers/: may include dartcatch/drivers/ (the trigger interface), nothing higher.

# The portable protocol core: standard headers only, no allocation, no exceptions, no OS, so the
# controller's firmware compiles these files too (-fno-exceptions -fno-rtti prove the first part).
file(GLOB PROTOCOL_SOURCES CONFIGURE_DEPENDS protocol/src/*.cpp)
add_library(dartcatch_trigger_protocol STATIC ${PROTOCOL_SOURCES})
target_include_directories(dartcatch_trigger_protocol PUBLIC protocol/include)
target_compile_options(dartcatch_trigger_protocol PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(dartcatch_trigger_protocol PRIVATE dartcatch_warnings)

# The host side: clock-sync fit and the libusb driver behind trigger::TriggerSource.
find_package(PkgConfig REQUIRED)
# GLOBAL: tests/vm/usb talks raw libusb to the emulator too.
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET GLOBAL libusb-1.0)
find_package(Threads REQUIRED)
file(GLOB HOST_SOURCES CONFIGURE_DEPENDS host/*.cpp)
add_library(dartcatch_firmware_host STATIC ${HOST_SOURCES})
target_include_directories(dartcatch_firmware_host PUBLIC include PRIVATE host)
target_link_libraries(dartcatch_firmware_host PUBLIC dartcatch_drivers dartcatch_trigger_protocol
  PRIVATE PkgConfig::LIBUSB Threads::Threads dartcatch_warnings)

# The device emulator: a FunctionFS USB gadget that speaks the protocol (tests, firmware reference).
file(GLOB EMULATOR_SOURCES CONFIGURE_DEPENDS emulator/*.cpp)
add_executable(dartcatch-trigger-emulator ${EMULATOR_SOURCES})
target_link_libraries(dartcatch-trigger-emulator PRIVATE dartcatch_trigger_protocol Threads::Threads dartcatch_warnings)
