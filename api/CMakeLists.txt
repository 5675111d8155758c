file(GLOB_RECURSE HEATMPC_API_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(heatmpc_api STATIC ${HEATMPC_API_SOURCES})
target_include_directories(heatmpc_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(heatmpc_api PUBLIC heatmpc_service
                                  nlohmann_json::nlohmann_json)
heatmpc_warnings(heatmpc_api)
