# The one executable, build/bin/heatmpc, with subcommands (serve, simulate, bench, ...).
file(GLOB_RECURSE HEATMPC_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)

# cpp-httplib: Debian ships it as a compiled library built with OpenSSL, zlib and brotli;
# its pkg-config flags carry the matching defines (the class layouts depend on them). The
# server speaks plain HTTP only; the forecast fetchers use its HTTPS client.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# libmosquitto (Debian's libmosquitto-dev): the MQTT client of the MQTT bridge.
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)

# The home-automation adapters (docs/home-automation.md), the folder server/automation/:
# MQTT bridge, Home Assistant discovery, forecast fetchers. A library of their own so
# tests/server/ can link them.
file(GLOB_RECURSE HEATMPC_AUTOMATION_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/automation/*.cc)
list(FILTER HEATMPC_SERVER_SOURCES EXCLUDE REGEX "/server/automation/")
add_library(heatmpc_automation STATIC ${HEATMPC_AUTOMATION_SOURCES})
target_include_directories(heatmpc_automation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(heatmpc_automation PUBLIC heatmpc_api PkgConfig::HTTPLIB
                                         PkgConfig::MOSQUITTO Threads::Threads)
heatmpc_warnings(heatmpc_automation)

add_executable(heatmpc ${HEATMPC_SERVER_SOURCES})
target_compile_definitions(heatmpc PRIVATE HEATMPC_VERSION="${PROJECT_VERSION}")
# heatmpc_reference only for `heatmpc bench ... --verify`; production control never calls it.
target_link_libraries(heatmpc PRIVATE heatmpc_automation heatmpc_api heatmpc_sim heatmpc_identification heatmpc_reference
                                      heatmpc_forecast
                                      spdlog::spdlog PkgConfig::HTTPLIB Threads::Threads)
heatmpc_warnings(heatmpc)
