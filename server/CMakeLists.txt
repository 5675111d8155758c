# The one executable, build/bin/heatmpc, with subcommands (serve, simulate, bench, ...).
file(GLOB_RECURSE HEATMPC_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(heatmpc ${HEATMPC_SERVER_SOURCES})
target_compile_definitions(heatmpc PRIVATE HEATMPC_VERSION="${PROJECT_VERSION}"
                                   HEATMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(heatmpc PRIVATE heatmpc_api spdlog::spdlog)
heatmpc_warnings(heatmpc)
