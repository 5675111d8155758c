# heatmpc_service: the houses as the service runs them, between api/ (HTTP) and core + db.
# Returns Status, knows no HTTP; also the wire format (JSON in and out) that REST, MQTT and
# the store share.
file(GLOB HEATMPC_SERVICE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(heatmpc_service STATIC ${HEATMPC_SERVICE_SOURCES})
target_include_directories(heatmpc_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(heatmpc_service PUBLIC heatmpc_control heatmpc_identification heatmpc_kpis heatmpc_io heatmpc_db
                                      nlohmann_json::nlohmann_json)
heatmpc_warnings(heatmpc_service)
