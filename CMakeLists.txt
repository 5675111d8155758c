cmake_minimum_required(VERSION 3.25)
project(heatmpc VERSION 0.23.0 LANGUAGES CXX)

# Layout and dependency direction (see README): server -> api -> {core, db}.
# core/io (house files, weather and price files) is its own library next to core.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HEATMPC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEATMPC_BUILD_TESTS "Build the tests" ON)
# libFuzzer targets of tests/fuzz/ (docs/fuzzing.md): clang only, in a build folder of its
# own (scripts/fuzz.sh configures build-fuzz/ with clang++-15). Our libraries get the
# coverage instrumentation and ASan+UBSan; the fuzz targets link libFuzzer's main.
option(HEATMPC_FUZZ "Build the libFuzzer targets (clang; see docs/fuzzing.md)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(HEATMPC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HEATMPC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HEATMPC_FUZZ needs clang (scripts/fuzz.sh uses clang++-15)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings as errors on our own code only; third-party headers come in as SYSTEM.
function(heatmpc_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
endfunction()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(BONMIN REQUIRED IMPORTED_TARGET bonmin)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET osi-clp)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

# Every build checks that includes point the allowed way (cmake/check_layering.cmake).
add_custom_target(layering ALL
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake
  COMMENT "Checking the layering of includes"
  VERBATIM)

add_subdirectory(core)
if(HEATMPC_FUZZ)
  # clang only: core/control runs both estimator upgrades with '|' on purpose (GCC, the
  # release compiler, has no such warning).
  target_compile_options(heatmpc_control PRIVATE -Wno-bitwise-instead-of-logical)
endif()
add_subdirectory(db)
add_subdirectory(service)
add_subdirectory(api)
add_subdirectory(server)

# What the program ships with, found at run time under <prefix>/share/heatmpc beside
# <prefix>/bin (server/resources.h). The build tree mirrors that layout with links to the
# source folders, so build/bin/heatmpc runs as it would installed.
set(HEATMPC_SHARE_ITEMS "houses:houses" "web-static:web-static" "data:data"
                        "node_modules/uplot/dist:vendor/uplot")
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/heatmpc/vendor)
foreach(item ${HEATMPC_SHARE_ITEMS})
  string(REPLACE ":" ";" pair ${item})
  list(GET pair 0 from)
  list(GET pair 1 to)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${from} ${CMAKE_BINARY_DIR}/share/heatmpc/${to} SYMBOLIC)
endforeach()

include(GNUInstallDirs)
install(TARGETS heatmpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY houses/ DESTINATION ${CMAKE_INSTALL_DATADIR}/heatmpc/houses)
install(DIRECTORY web-static/ DESTINATION ${CMAKE_INSTALL_DATADIR}/heatmpc/web-static)
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/heatmpc/data
        PATTERN "heatmpc.sqlite*" EXCLUDE PATTERN "token" EXCLUDE PATTERN "*.lock" EXCLUDE)
# The dashboard's chart library as npm installs it (scripts/install-deps.sh runs npm ci).
install(DIRECTORY node_modules/uplot/dist/ DESTINATION ${CMAKE_INSTALL_DATADIR}/heatmpc/vendor/uplot)

if(HEATMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HEATMPC_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
include(packaging/cpack.cmake)  # systemd unit and the .deb (README, "Install on a Raspberry Pi / Debian box")
