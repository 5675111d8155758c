# Fails when an #include points the wrong way (README, "What is where"):
#   cmake -DROOT=<source dir> -P cmake/check_layering.cmake
# Run by the build (target `layering`, part of ALL) and by tests/layering/check_layering.sh,
# which also shows it failing on a tree with a wrong edge.
#
# Rules, by the folder a file lives in:
#  * project includes ("folder/file.h") only from the folders listed for it below;
#  * core/<m>/internal/ headers only from core/<m>/ itself (and tests);
#  * third-party headers only where their layer is: nlohmann-json in core/io, service, api,
#    server; SQLite in db; cpp-httplib and spdlog in server; Coin-OR (Ipopt, Bonmin) in
#    core/solvers and core/reference.
# tests/ may include anything.

if(NOT ROOT)
  message(FATAL_ERROR "check_layering: pass -DROOT=<source dir>")
endif()

set(core_all core/common core/house core/signals core/model core/estimation core/solvers
             core/control core/kpis core/scenario core/sim core/io core/identification
             core/forecast)
set(allowed_core/common core/common)
set(allowed_core/house core/house core/common)
set(allowed_core/signals core/signals core/house core/common)
set(allowed_core/model core/model core/house core/common)
set(allowed_core/estimation core/estimation core/model core/house core/common)
set(allowed_core/solvers core/solvers core/common)
set(allowed_core/control core/control core/estimation core/model core/solvers core/house
                         core/signals core/common core/forecast)
set(allowed_core/reference core/reference core/control core/estimation core/model core/solvers
                           core/house core/signals core/common)
set(allowed_core/scenario core/scenario core/signals core/common)
set(allowed_core/kpis core/kpis core/common)
set(allowed_core/sim core/sim core/control core/kpis core/scenario core/estimation core/model
                     core/house core/signals core/common)
set(allowed_core/identification core/identification core/estimation core/model core/house
                                core/common)
set(allowed_core/io core/io core/scenario core/house core/signals core/common)
set(allowed_core/forecast core/forecast core/signals core/common)
set(allowed_db db core/house core/signals core/common)
set(allowed_service service db ${core_all})
# api reaches the store only through service/ (README, "What is where").
set(allowed_api api service ${core_all})
set(allowed_server server api service db core/reference ${core_all})

set(third_nlohmann core/io service api server)
set(third_sqlite db)
set(third_httplib server)
set(third_spdlog server)
set(third_coin core/solvers core/reference)

set(violations "")
foreach(folder core/common core/house core/signals core/model core/estimation core/solvers
               core/control core/reference core/kpis core/scenario core/sim core/io core/identification
               core/forecast db
               service
               api server)
  file(GLOB_RECURSE files "${ROOT}/${folder}/*.h" "${ROOT}/${folder}/*.cc")
  foreach(file ${files})
    file(RELATIVE_PATH rel "${ROOT}" "${file}")
    file(STRINGS "${file}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    foreach(line ${lines})
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]+)[>\"].*$" "\\1" target "${line}")
      set(why "")
      if(line MATCHES "\"")
        # A project header: its folder is the path up to the file name (core/x or db, ...).
        string(REGEX MATCH "^(core/[a-z_]+|[a-z_]+)" target_folder "${target}")
        if(target MATCHES "^core/([a-z_]+)/internal/")
          if(NOT folder STREQUAL "core/${CMAKE_MATCH_1}")
            set(why "includes another module's internal header")
          endif()
        endif()
        list(FIND allowed_${folder} "${target_folder}" found)
        if(found EQUAL -1)
          set(why "${folder} may not depend on ${target_folder}")
        endif()
      else()
        set(layer "")
        if(target MATCHES "^nlohmann/")
          set(layer nlohmann)
        elseif(target MATCHES "^sqlite3")
          set(layer sqlite)
        elseif(target MATCHES "^httplib")
          set(layer httplib)
        elseif(target MATCHES "^spdlog/")
          set(layer spdlog)
        elseif(target MATCHES "^(coin/|Ip[A-Z]|Bon[A-Z]|Cbc|Osi)")
          set(layer coin)
        endif()
        if(layer)
          list(FIND third_${layer} "${folder}" found)
          if(found EQUAL -1)
            set(why "${folder} may not use ${layer} (only ${third_${layer}})")
          endif()
        endif()
      endif()
      if(why)
        list(APPEND violations "${rel}: #include ${target}: ${why}")
      endif()
    endforeach()
  endforeach()
endforeach()

if(violations)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "layering: wrong dependency edges:\n  ${text}")
endif()
message(STATUS "layering: every include points the allowed way")
