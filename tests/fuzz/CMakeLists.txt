# libFuzzer targets (docs/fuzzing.md), built only with -DHEATMPC_FUZZ=ON (clang): one per
# kind of outside input. Each runs under ctest (label "fuzz") for HEATMPC_FUZZ_SECONDS
# (default 20) from its seed corpus in corpus/<target>/ with the JSON dictionary; a crash,
# a sanitizer report, a timeout or a broken invariant fails the test.

add_library(heatmpc_fuzz_support STATIC
  fuzz_support.cc
  ${PROJECT_SOURCE_DIR}/tests/support/fake_control_engine.cc
  ${PROJECT_SOURCE_DIR}/tests/support/test_house.cc)
target_link_libraries(heatmpc_fuzz_support PUBLIC heatmpc_api heatmpc_io)
target_compile_definitions(heatmpc_fuzz_support PUBLIC HEATMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
heatmpc_warnings(heatmpc_fuzz_support)

# name -> libraries beyond the support library
set(HEATMPC_FUZZERS
  "wire_body:heatmpc_api"
  "house_file:heatmpc_io"
  "data_files:heatmpc_io"
  "fetchers:heatmpc_automation"
  "mqtt_command:heatmpc_automation"
  "router:heatmpc_api")

add_custom_target(heatmpc_fuzzers)
foreach(item ${HEATMPC_FUZZERS})
  string(REPLACE ":" ";" pair ${item})
  list(GET pair 0 name)
  list(GET pair 1 libs)
  add_executable(fuzz_${name} ${name}_fuzzer.cc)
  target_link_libraries(fuzz_${name} PRIVATE heatmpc_fuzz_support ${libs})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  heatmpc_warnings(fuzz_${name})
  add_dependencies(heatmpc_fuzzers fuzz_${name})
  add_test(NAME fuzz.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_BINARY_DIR}/fuzz-work/${name})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 1800)
endforeach()
