# Run by `cmake --install` and by cpack (cmake/NavgwInstall.cmake), with the prefix actually installed to:
# the default configuration and the systemd unit name that prefix's paths. Inputs: NAVGW_SOURCE_DIR,
# NAVGW_WORK_DIR (a build-tree directory), CMAKE_INSTALL_PREFIX; DESTDIR is honoured by file(INSTALL).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(sysconf_dir /etc)
  set(unit_dir /lib/systemd/system)
else()
  set(sysconf_dir "${CMAKE_INSTALL_PREFIX}/etc")
  set(unit_dir "${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
endif()
set(NAVGW_BINDIR "${CMAKE_INSTALL_PREFIX}/bin")
set(NAVGW_DOCDIR "${CMAKE_INSTALL_PREFIX}/share/doc/navgw")
set(NAVGW_CONFIG "${sysconf_dir}/navgw/navgw.toml")
set(share_dir "${CMAKE_INSTALL_PREFIX}/share/navgw")
configure_file("${NAVGW_SOURCE_DIR}/gateway/systemd/navgw.service.in" "${NAVGW_WORK_DIR}/navgw.service" @ONLY)
file(INSTALL DESTINATION "${unit_dir}" TYPE FILE FILES "${NAVGW_WORK_DIR}/navgw.service")

# The default configuration: the example for dbc/vehicle_sensors.dbc, made for a target: the bus on can0,
# the DBCs of the installation, the solution kept in the unit's StateDirectory and read back at start.
file(READ "${NAVGW_SOURCE_DIR}/gateway/config/vehicle_sensors.toml" text)
function(edit pattern replacement)  # a change the example no longer allows is an error, not a silent miss
  string(REGEX MATCH "${pattern}" found "${text}")
  if(NOT found)
    message(FATAL_ERROR "navgw install: gateway/config/vehicle_sensors.toml has no '${pattern}' to make "
                        "the default configuration from (packaging/NavgwInstallSystem.cmake)")
  endif()
  string(REGEX REPLACE "${pattern}" "${replacement}" text "${text}")
  set(text "${text}" PARENT_SCOPE)
endfunction()
edit("\ninterface = \"vcan0\"" "\ninterface = \"can0\"")
edit("\"\\.\\./\\.\\./dbc/" "\"${share_dir}/dbc/")
edit("\nsource = \"config\"" "\nsource = \"stored\"")
edit("\n# state_file = \"/var/lib/navgw/state.toml\"" "\nstate_file = \"/var/lib/navgw/state.toml\"")
edit("\n# state_write_interval_s = " "\nstate_write_interval_s = ")
file(WRITE "${NAVGW_WORK_DIR}/navgw.toml"
     "# ${NAVGW_CONFIG}: navgw's configuration for `systemctl start navgw` (the unit runs\n"
     "# `navgw run --config ${NAVGW_CONFIG}`). Made at installation from the example\n"
     "# ${share_dir}/gateway/config/vehicle_sensors.toml: the bus on can0, the DBCs of\n"
     "# ${share_dir}/dbc, the last solution kept in /var/lib/navgw (the unit's StateDirectory) and read\n"
     "# back at start ([init] source = \"stored\"; the configured pose until a first solution is stored).\n"
     "# Edit it for your vehicle: the interface, your DBC and signal names, [init], [vehicle] (README,\n"
     "# \"Deployment\" and \"Configuration reference\"). An upgrade keeps your edits.\n#\n${text}")
set(config_dir "${sysconf_dir}/navgw")
if(EXISTS "$ENV{DESTDIR}${config_dir}/navgw.toml")
  # A plain `cmake --install` over an edited configuration keeps it, as dpkg does with a conffile.
  file(INSTALL DESTINATION "${config_dir}" TYPE FILE RENAME navgw.toml.default FILES "${NAVGW_WORK_DIR}/navgw.toml")
  message(STATUS "Kept: $ENV{DESTDIR}${config_dir}/navgw.toml (the new default is navgw.toml.default)")
else()
  file(INSTALL DESTINATION "${config_dir}" TYPE FILE FILES "${NAVGW_WORK_DIR}/navgw.toml")
endif()
