# core/: one library per folder, each linking only what it uses (README, "What is where").
# The allowed include edges between folders are checked by cmake/check_layering.cmake at
# configure time; the link graph below says the same thing to the linker.
#
#   common    status, units, time                        (nothing)
#   house     the house file's in-memory form            common
#   signals   measurements, forecasts, setpoints, plans, house common
#             the bill's and export prices (tariffs)
#   model     multi-zone, single-zone, heat pump         house common, Eigen
#   estimation EKF and KF                                model house common
#   solvers   dense QP, Ipopt adapter and its lock, MILP common, Eigen, Ipopt and Clp (private)
#   control   both MPCs, the loop, rule-based baseline   estimation model solvers house signals
#                                                        forecast
#   reference Ipopt/Bonmin references, instances         control solvers, Ipopt+Bonmin (private)
#             (tests and `heatmpc bench` only)
#   scenario  scenario data and the synthetic winter     signals common
#   kpis      the one KPI implementation                 common
#   sim       plant twin, forecaster, closed loop        control scenario model kpis
#   io        house files, EPW, price and CSV readers    scenario house signals, nlohmann-json
#   identification grey-box fit of the multi-zone model   estimation model house common
#   forecast  prices past the published day, baselines signals common

# heatmpc_module(NAME folder [DEPS targets...] [PRIVATE_DEPS targets...])
function(heatmpc_module name folder)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cc)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    heatmpc_warnings(${name})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  endif()
endfunction()

heatmpc_module(heatmpc_common common)
heatmpc_module(heatmpc_house house DEPS heatmpc_common)
heatmpc_module(heatmpc_signals signals DEPS heatmpc_house heatmpc_common)
heatmpc_module(heatmpc_model model DEPS heatmpc_house heatmpc_common Eigen3::Eigen)
heatmpc_module(heatmpc_estimation estimation DEPS heatmpc_model)
heatmpc_module(heatmpc_solvers solvers DEPS heatmpc_common Eigen3::Eigen Threads::Threads
               PRIVATE_DEPS PkgConfig::IPOPT PkgConfig::CLP)
heatmpc_module(heatmpc_forecast forecast DEPS heatmpc_signals heatmpc_common)
heatmpc_module(heatmpc_control control
               DEPS heatmpc_estimation heatmpc_model heatmpc_solvers heatmpc_house heatmpc_signals
                    heatmpc_forecast)
heatmpc_module(heatmpc_reference reference DEPS heatmpc_control heatmpc_solvers
               PRIVATE_DEPS PkgConfig::IPOPT PkgConfig::BONMIN)
heatmpc_module(heatmpc_scenario scenario DEPS heatmpc_signals heatmpc_common)
heatmpc_module(heatmpc_kpis kpis DEPS heatmpc_common)
heatmpc_module(heatmpc_sim sim DEPS heatmpc_control heatmpc_scenario heatmpc_model heatmpc_kpis)
heatmpc_module(heatmpc_io io DEPS heatmpc_scenario heatmpc_house heatmpc_signals
               PRIVATE_DEPS nlohmann_json::nlohmann_json)
heatmpc_module(heatmpc_identification identification
               DEPS heatmpc_estimation heatmpc_model heatmpc_house heatmpc_common)
