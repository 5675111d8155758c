file(GLOB HEATMPC_DB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/sqlite/*.cc)
add_library(heatmpc_db STATIC ${HEATMPC_DB_SOURCES})
target_include_directories(heatmpc_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(heatmpc_db PUBLIC heatmpc_signals heatmpc_house PRIVATE SQLite::SQLite3)
heatmpc_warnings(heatmpc_db)
