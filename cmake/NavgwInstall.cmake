# Installation layout and the Debian package.
#
# Component "runtime" (what the .deb holds), for an installation prefix P:
#   P/bin/navgw
#   P/share/navgw/<path in the repository>: dbc/*.dbc, gateway/config/*.toml (the example configurations,
#                  whose relative paths therefore resolve as in the repository) and testdata/comma2k19_rav4
#                  (the RAV4 example's log, truth and DBC); cli's data_file_candidates() finds the default
#                  DBCs there from the binary (P/bin/navgw -> P/share/navgw/dbc/...), so both directories
#                  are fixed, not CMAKE_INSTALL_BINDIR/DATADIR
#   P/share/doc/navgw/: README.md, copyright, changelog.gz
#   <sysconf>/navgw/navgw.toml: the default configuration (a conffile), made from
#                  gateway/config/vehicle_sensors.toml at install time (packaging/NavgwInstallSystem.cmake)
#   <unitdir>/navgw.service: from gateway/systemd/navgw.service.in, with P's paths
# with <sysconf> = /etc and <unitdir> = /lib/systemd/system for P = /usr (the package), else P/etc and
# P/lib/systemd/system (a scratch or /usr/local installation stays inside its prefix).
# Component "development": the pure libraries (static) with their headers, the CMake package
# (find_package(navgw CONFIG): navgw::can_protocol, navgw::nav, navgw::sim, navgw::fusion) and one
# pkg-config file per library (navgw-can_protocol, navgw-nav, navgw-sim, navgw-fusion).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(NAVGW_SHARE_DIR share/navgw)
set(NAVGW_DOC_DIR share/doc/navgw)

# ---- runtime ----------------------------------------------------------------------------------------
install(TARGETS navgw RUNTIME DESTINATION bin COMPONENT runtime)
install(FILES dbc/vehicle_sensors.dbc dbc/nav_output.dbc DESTINATION ${NAVGW_SHARE_DIR}/dbc COMPONENT runtime)
install(FILES gateway/config/vehicle_sensors.toml gateway/config/rav4.toml gateway/config/rav4_ins.toml
              gateway/config/rav4_phone.toml gateway/config/rav4_phone_ins.toml
        DESTINATION ${NAVGW_SHARE_DIR}/gateway/config COMPONENT runtime)
install(FILES testdata/comma2k19_rav4/can.log testdata/comma2k19_rav4/truth.csv
              testdata/comma2k19_rav4/toyota_rav4_2017.dbc testdata/comma2k19_rav4/README.md
              testdata/comma2k19_rav4/PROVENANCE.md testdata/comma2k19_rav4/LICENSE-comma2k19.txt
              testdata/comma2k19_rav4/LICENSE-opendbc.txt
        DESTINATION ${NAVGW_SHARE_DIR}/testdata/comma2k19_rav4 COMPONENT runtime)

# Debian's changelog, compressed as policy wants it (gzip -9n: no name or time stamp in the header).
string(TIMESTAMP navgw_changelog_date "%a, %d %b %Y %H:%M:%S +0000" UTC)
set(NAVGW_MAINTAINER "navgw developers <navgw@example.org>")
configure_file(packaging/changelog.in ${PROJECT_BINARY_DIR}/packaging/changelog @ONLY)
execute_process(COMMAND gzip -9nf ${PROJECT_BINARY_DIR}/packaging/changelog RESULT_VARIABLE navgw_gzip_rc)
if(NOT navgw_gzip_rc EQUAL 0)
  message(FATAL_ERROR "navgw: gzip of packaging/changelog failed")
endif()
install(FILES README.md packaging/copyright ${PROJECT_BINARY_DIR}/packaging/changelog.gz
        DESTINATION ${NAVGW_DOC_DIR} COMPONENT runtime)

# The configuration and the unit depend on the prefix the installation actually uses (CPack installs with
# /usr, whatever this tree was configured with), so they are made at install time.
install(CODE "set(NAVGW_SOURCE_DIR [[${PROJECT_SOURCE_DIR}]])
set(NAVGW_WORK_DIR [[${PROJECT_BINARY_DIR}/packaging]])
include([[${PROJECT_SOURCE_DIR}/packaging/NavgwInstallSystem.cmake]])" COMPONENT runtime)

# ---- development ------------------------------------------------------------------------------------
# Installed file names carry the project's name (libnavgw_nav.a, not libnav.a) so that they cannot clash in
# a shared lib directory; the targets keep their names.
set(navgw_libraries can_protocol nav sim fusion)
foreach(lib IN LISTS navgw_libraries)
  set_target_properties(${lib} PROPERTIES OUTPUT_NAME navgw_${lib})
endforeach()
set_target_properties(navgw_warnings PROPERTIES EXPORT_NAME warnings)
install(TARGETS ${navgw_libraries} navgw_warnings EXPORT navgwTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
foreach(module IN LISTS navgw_libraries)
  install(DIRECTORY ${module}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development)
endforeach()
set(NAVGW_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/navgw)
install(EXPORT navgwTargets NAMESPACE navgw:: DESTINATION ${NAVGW_CMAKE_DIR} COMPONENT development)
configure_package_config_file(packaging/navgwConfig.cmake.in ${PROJECT_BINARY_DIR}/packaging/navgwConfig.cmake
                              INSTALL_DESTINATION ${NAVGW_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/packaging/navgwConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/packaging/navgwConfig.cmake
              ${PROJECT_BINARY_DIR}/packaging/navgwConfigVersion.cmake
        DESTINATION ${NAVGW_CMAKE_DIR} COMPONENT development)

# pkg-config: ${pcfiledir}-relative prefix, so that a relocated tree still works.
function(navgw_pkg_config lib requires description)
  set(NAVGW_PC_NAME navgw-${lib})
  set(NAVGW_PC_LIB navgw_${lib})
  set(NAVGW_PC_REQUIRES "${requires}")
  set(NAVGW_PC_DESCRIPTION "${description}")
  file(RELATIVE_PATH NAVGW_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
  string(REGEX REPLACE "/$" "" NAVGW_PC_TO_PREFIX "${NAVGW_PC_TO_PREFIX}")
  configure_file(${PROJECT_SOURCE_DIR}/packaging/navgw.pc.in ${PROJECT_BINARY_DIR}/packaging/navgw-${lib}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/packaging/navgw-${lib}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
          COMPONENT development)
endfunction()
navgw_pkg_config(can_protocol "" "navgw CAN protocol: frames, DBC parser and writer, signal codec, E2E, candump I/O")
navgw_pkg_config(nav "eigen3" "navgw navigation core: Earth model, strapdown mechanizations, Kalman filters")
navgw_pkg_config(sim "navgw-nav navgw-can_protocol" "navgw vehicle and sensor simulator")
navgw_pkg_config(fusion "navgw-nav" "navgw navigators: dead reckoning, planar and strapdown filters")

# ---- the Debian package (cpack -G DEB; ./setup.sh package) ------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME navgw)
set(CPACK_PACKAGE_VENDOR navgw)
set(CPACK_PACKAGE_CONTACT "${NAVGW_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "CAN-bus navigation gateway")
# Install into the staging directory with DESTDIR and the real prefix, /usr whatever this tree was
# configured with: /etc and /lib/systemd/system are absolute, and the install-time script chooses them
# from the prefix.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME navgw)
set(CPACK_DEBIAN_RUNTIME_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION net)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The synopsis is CPACK_PACKAGE_DESCRIPTION_SUMMARY; cpack indents these lines and marks the empty one.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "navgw sits on a land vehicle's CAN bus (SocketCAN), decodes wheel
speeds, IMU, barometer, magnetometer, gear, steering and GNSS frames with the
vehicle's DBC file, computes a navigation solution (dead reckoning, strapdown
inertial navigation with a Kalman filter) and sends it as CAN frames.

This package holds the navgw program, its systemd service (enabled, not
started: edit /etc/navgw/navgw.toml first), the output and sensor DBCs, and
example configurations with a real vehicle's CAN log.")
# dpkg-shlibdeps finds the shared libraries; deb-systemd-helper/-invoke come from init-system-helpers.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "init-system-helpers (>= 1.54~)")
foreach(script conffiles postinst prerm postrm)
  # file(COPY) keeps the source's mode: 0755 for the maintainer scripts, as dpkg wants.
  file(COPY packaging/debian/${script} DESTINATION ${PROJECT_BINARY_DIR}/packaging/debian)
endforeach()
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
    ${PROJECT_BINARY_DIR}/packaging/debian/conffiles ${PROJECT_BINARY_DIR}/packaging/debian/postinst
    ${PROJECT_BINARY_DIR}/packaging/debian/prerm ${PROJECT_BINARY_DIR}/packaging/debian/postrm)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
