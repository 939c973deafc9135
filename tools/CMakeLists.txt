# tools/: the programs people run. The commands live in a library so tests can drive them.
file(GLOB_RECURSE TOOLS_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER TOOLS_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(dartcatch_tools STATIC ${TOOLS_SOURCES})
target_include_directories(dartcatch_tools PUBLIC include PRIVATE src)
target_link_libraries(dartcatch_tools PUBLIC dartcatch_rt dartcatch_drivers dartcatch_firmware_host PRIVATE dartcatch_warnings)

add_executable(dartcatch src/main.cpp)
target_link_libraries(dartcatch PRIVATE dartcatch_tools dartcatch_warnings)
