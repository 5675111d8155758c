# The one executable, build/bin/heatmpc, with subcommands (serve, simulate, bench, ...).
file(GLOB_RECURSE HEATMPC_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(heatmpc ${HEATMPC_SERVER_SOURCES})
target_compile_definitions(heatmpc PRIVATE HEATMPC_VERSION="${PROJECT_VERSION}")
# heatmpc_reference only for `heatmpc bench ... --verify`; production control never calls it.
target_link_libraries(heatmpc PRIVATE heatmpc_api heatmpc_sim heatmpc_reference spdlog::spdlog)
heatmpc_warnings(heatmpc)

# cpp-httplib: Debian ships it as a compiled library built with OpenSSL, zlib and brotli;
# its pkg-config flags carry the matching defines (the class layouts depend on them). The
# server speaks plain HTTP only.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(heatmpc PRIVATE PkgConfig::HTTPLIB Threads::Threads)
