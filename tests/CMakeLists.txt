find_package(GTest REQUIRED)
include(GoogleTest)

# Fast unit tests: every *_test.cc under tests/ except tests/slow/ and tests/integration/.
file(GLOB_RECURSE HEATMPC_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(FILTER HEATMPC_UNIT_TESTS EXCLUDE REGEX "/tests/(slow|integration|layering)/")
file(GLOB_RECURSE HEATMPC_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cc)

add_library(heatmpc_test_support STATIC ${HEATMPC_TEST_SUPPORT})
target_link_libraries(heatmpc_test_support PUBLIC heatmpc_api heatmpc_sim heatmpc_identification heatmpc_reference GTest::gtest)
target_compile_definitions(heatmpc_test_support PUBLIC
  HEATMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
heatmpc_warnings(heatmpc_test_support)

add_executable(heatmpc_tests ${HEATMPC_UNIT_TESTS})
target_link_libraries(heatmpc_tests PRIVATE heatmpc_test_support GTest::gtest_main
                                    SQLite::SQLite3)
# tests/core/forecast/: the price forecaster (linked by nothing else the tests use).
target_link_libraries(heatmpc_tests PRIVATE heatmpc_forecast)
# tests/server/: the MQTT bridge's command handling, discovery, fetchers and tariffs.
target_link_libraries(heatmpc_tests PRIVATE heatmpc_automation)
heatmpc_warnings(heatmpc_tests)
gtest_discover_tests(heatmpc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Slow reference comparisons (minutes each): labelled "slow", skipped by default.
file(GLOB_RECURSE HEATMPC_SLOW_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slow/*_test.cc)
if(HEATMPC_SLOW_TESTS)
  add_executable(heatmpc_slow_tests ${HEATMPC_SLOW_TESTS})
  target_link_libraries(heatmpc_slow_tests PRIVATE heatmpc_test_support GTest::gtest_main)
  heatmpc_warnings(heatmpc_slow_tests)
  gtest_discover_tests(heatmpc_slow_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS slow TIMEOUT 3600)
endif()

# Curl-driven integration tests: tests/integration/*.sh, run against the real binary.
file(GLOB HEATMPC_INTEGRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.sh)
foreach(script ${HEATMPC_INTEGRATION_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME integration.${name} COMMAND bash ${script} $<TARGET_FILE:heatmpc>)
  set_tests_properties(integration.${name} PROPERTIES LABELS integration TIMEOUT 900)
endforeach()

# The layering check passes on the tree and rejects wrong edges (cmake/check_layering.cmake).
add_test(NAME layering.check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.sh)

# The service's locks checked by clang's thread-safety analysis (service/thread_annotations.h).
add_test(NAME layering.thread_safety
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering/thread_safety.sh ${CMAKE_BINARY_DIR})
set_tests_properties(layering.thread_safety PROPERTIES TIMEOUT 900)
