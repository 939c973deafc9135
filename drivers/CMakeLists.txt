# drivers/: hardware-facing code and its simulated counterparts (camera model, recordings,
# the scene simulator that stands in for the cell). Lowest layer: includes nothing of ours.
file(GLOB_RECURSE DRIVERS_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(dartcatch_drivers STATIC ${DRIVERS_SOURCES})
target_include_directories(dartcatch_drivers PUBLIC include PRIVATE src)
target_link_libraries(dartcatch_drivers PUBLIC Eigen3::Eigen PRIVATE dartcatch_warnings)

# The Aravis GigE/USB3 Vision backend (drivers/src/aravis, docs/cameras.md). Private: nothing
# above drivers/ sees an Aravis or GLib header.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
target_link_libraries(dartcatch_drivers PRIVATE PkgConfig::ARAVIS)

# libgpiod 1.6 for the GPIO trigger source (drivers/src/trigger/gpio_*, docs/trigger.md). Private
# like Aravis: nothing above drivers/ sees gpiod.h.
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
target_link_libraries(dartcatch_drivers PRIVATE PkgConfig::GPIOD)
