cmake_minimum_required(VERSION 3.25)
project(heatmpc VERSION 0.1.0 LANGUAGES CXX)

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

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(HEATMPC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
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
add_subdirectory(db)
add_subdirectory(api)
add_subdirectory(server)

if(HEATMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
