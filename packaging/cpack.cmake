# Installed like a service (README, "Install on a Raspberry Pi / Debian box"): the systemd
# unit beside the program, and a .deb by CPack (`cpack --config build/CPackConfig.cmake`).
# Included at the end of the top CMakeLists.txt.

# The unit names the program where this install puts it (/usr/bin in the .deb).
install(CODE "
  set(HEATMPC_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(HEATMPC_DOCDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
  configure_file(\"${CMAKE_CURRENT_LIST_DIR}/heatmpc.service.in\"
                 \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/heatmpc.service\" @ONLY)
  message(STATUS \"Installing: \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/heatmpc.service\")
")
install(FILES ${CMAKE_CURRENT_LIST_DIR}/heatmpc.default ${PROJECT_SOURCE_DIR}/README.md
              ${PROJECT_SOURCE_DIR}/docs/home-automation.md ${PROJECT_SOURCE_DIR}/docs/service.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME heatmpc)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "heatmpc maintainers <heatmpc@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "heating controller for heat-pump, underfloor-heated houses (hierarchical MPC)")
set(CPACK_PACKAGE_DESCRIPTION
    "heatmpc runs a two-level model predictive controller for heat pumps and floor heating
as a web service: REST API, dashboard, MQTT with Home Assistant discovery, fetched
day-ahead prices and weather. Installs heatmpc.service (DynamicUser, state in
/var/lib/heatmpc), enabled and started on a first install.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES TRUE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
# Shared-library dependencies from dpkg-shlibdeps: Ipopt, Bonmin, SQLite, libmosquitto, ...
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# HTTPS to the forecast services needs the CA certificates; a broker is optional.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "ca-certificates")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "mosquitto")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_LIST_DIR}/debian/postinst
                                       ${CMAKE_CURRENT_LIST_DIR}/debian/prerm
                                       ${CMAKE_CURRENT_LIST_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
include(CPack)
