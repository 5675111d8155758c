# heatmpc_core: models, estimators, controllers, simulator. Plain C++ on Eigen; the
# solver libraries are linked PRIVATE so no Coin header leaks into users of core.
file(GLOB_RECURSE HEATMPC_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER HEATMPC_CORE_SOURCES EXCLUDE REGEX "/core/io/")
add_library(heatmpc_core STATIC ${HEATMPC_CORE_SOURCES})
target_include_directories(heatmpc_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(heatmpc_core PUBLIC Eigen3::Eigen Threads::Threads
                                   PRIVATE PkgConfig::IPOPT PkgConfig::BONMIN)
heatmpc_warnings(heatmpc_core)

# heatmpc_io: reading files (house JSON, weather and price files) into core types.
file(GLOB_RECURSE HEATMPC_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cc)
add_library(heatmpc_io STATIC ${HEATMPC_IO_SOURCES})
target_link_libraries(heatmpc_io PUBLIC heatmpc_core PRIVATE nlohmann_json::nlohmann_json)
heatmpc_warnings(heatmpc_io)
