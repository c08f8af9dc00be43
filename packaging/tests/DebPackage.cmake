# The Debian package as a user gets it: cpack builds navgw_<version>_<arch>.deb from this build tree, lintian
# finds no error in it, its control data and file list are what cmake/NavgwInstall.cmake promises, and the
# programs unpacked into a scratch root (dpkg -x) run: --version, a replay of the packaged RAV4 example,
# and a simulated drive (default DBC found from the installed binary) replayed with the default /etc config.
#
# Run with: cmake -DBUILD_DIR=<build tree> -DWORK_DIR=<fresh build-tree dir> -DVERSION=<project version>
#                 -P DebPackage.cmake
function(fail what)
  message(FATAL_ERROR "navgw .deb: ${what}")
endfunction()

function(run description)  # run(<description> <command...>): output in run_output; failure shows it
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    fail("${description} failed (exit ${rc}):\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

function(expect_match text regex what)
  if(NOT text MATCHES "${regex}")
    fail("${what}: no match for '${regex}' in:\n${text}")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
run("dpkg --print-architecture" dpkg --print-architecture)
string(STRIP "${run_output}" arch)
run("cpack" cpack --config "${BUILD_DIR}/CPackConfig.cmake" -B "${WORK_DIR}")
set(deb "${WORK_DIR}/navgw_${VERSION}_${arch}.deb")
if(NOT EXISTS "${deb}")
  file(GLOB made "${WORK_DIR}/*.deb")
  fail("cpack made '${made}', not ${deb}")
endif()

# ---- control data ----
run("dpkg-deb --show" dpkg-deb --show [[--showformat=${Package} ${Version} ${Architecture}\n${Depends}\n]] "${deb}")
set(control "${run_output}")
expect_match("${control}" "^navgw ${VERSION} ${arch}\n" "control")
# shlibdeps: the shared libraries navgw links (C++ runtime, fmt, spdlog, toml++, systemd), and the helpers
# of the maintainer scripts.
foreach(dependency "libc6 \\(>= " "libstdc\\+\\+6 \\(>= " "libfmt[0-9]+ " "libspdlog[0-9.a-z-]+" "libtomlplusplus[0-9]+ "
                   "libsystemd0" "init-system-helpers \\(>= 1.54~\\)")
  expect_match("${control}" "\n[^\n]*${dependency}" "Depends")
endforeach()
file(MAKE_DIRECTORY "${WORK_DIR}/control")
run("dpkg-deb --control" dpkg-deb --control "${deb}" "${WORK_DIR}/control")
file(READ "${WORK_DIR}/control/conffiles" conffiles)
if(NOT conffiles STREQUAL "/etc/navgw/navgw.toml\n")
  fail("conffiles is '${conffiles}', not /etc/navgw/navgw.toml")
endif()
file(READ "${WORK_DIR}/control/postinst" postinst)
expect_match("${postinst}" "deb-systemd-helper enable 'navgw.service'" "postinst enables the unit")
if(postinst MATCHES "deb-systemd-invoke (start|restart) ")
  fail("postinst starts the service on installation; it must only be enabled")
endif()

# ---- the file list ----
run("dpkg-deb --contents" dpkg-deb --contents "${deb}")
string(REGEX MATCHALL "\\./[^\n]*[^/\n]\n" entries "${run_output}")
set(files "")
foreach(entry IN LISTS entries)
  string(REGEX REPLACE "^\\.(.*)\n$" "\\1" path "${entry}")
  list(APPEND files "${path}")
endforeach()
list(SORT files)
set(expected
    /etc/navgw/navgw.toml
    /lib/systemd/system/navgw.service
    /usr/bin/navgw
    /usr/share/doc/navgw/README.md
    /usr/share/doc/navgw/changelog.gz
    /usr/share/doc/navgw/copyright
    /usr/share/navgw/dbc/nav_output.dbc
    /usr/share/navgw/dbc/vehicle_sensors.dbc
    /usr/share/navgw/gateway/config/rav4.toml
    /usr/share/navgw/gateway/config/rav4_ins.toml
    /usr/share/navgw/gateway/config/rav4_phone.toml
    /usr/share/navgw/gateway/config/rav4_phone_ins.toml
    /usr/share/navgw/gateway/config/vehicle_sensors.toml
    /usr/share/navgw/testdata/comma2k19_rav4/LICENSE-comma2k19.txt
    /usr/share/navgw/testdata/comma2k19_rav4/LICENSE-opendbc.txt
    /usr/share/navgw/testdata/comma2k19_rav4/PROVENANCE.md
    /usr/share/navgw/testdata/comma2k19_rav4/README.md
    /usr/share/navgw/testdata/comma2k19_rav4/can.log
    /usr/share/navgw/testdata/comma2k19_rav4/toyota_rav4_2017.dbc
    /usr/share/navgw/testdata/comma2k19_rav4/truth.csv)
list(SORT expected)
if(NOT files STREQUAL expected)
  string(REPLACE ";" "\n  " got "${files}")
  fail("the package holds:\n  ${got}")
endif()

# ---- unpacked into a scratch root ----
set(root "${WORK_DIR}/root")
run("dpkg -x" dpkg -x "${deb}" "${root}")
file(READ "${root}/lib/systemd/system/navgw.service" unit)
expect_match("${unit}" "\nExecStart=/usr/bin/navgw run --config /etc/navgw/navgw.toml\n" "navgw.service")
expect_match("${unit}" "\nAmbientCapabilities=CAP_NET_RAW\n" "navgw.service")
expect_match("${unit}" "\nCapabilityBoundingSet=CAP_NET_RAW\n" "navgw.service")
expect_match("${unit}" "\nStateDirectory=navgw\n" "navgw.service")
run("getcap" sh -c "command -v getcap >/dev/null && getcap '${root}/usr/bin/navgw' || true")
if(run_output MATCHES "cap_")
  fail("the binary carries file capabilities (${run_output}); the unit grants CAP_NET_RAW")
endif()

set(navgw "${root}/usr/bin/navgw")
run("navgw --version" "${navgw}" --version)
expect_match("${run_output}" "^navgw ${VERSION}\n$" "navgw --version")

set(share "${root}/usr/share/navgw")
run("navgw replay of the packaged RAV4 example" "${navgw}" replay --config "${share}/gateway/config/rav4.toml"
    "${share}/testdata/comma2k19_rav4/can.log" --truth "${share}/testdata/comma2k19_rav4/truth.csv"
    --out "${WORK_DIR}/rav4")
# It navigates as in the source tree: docs/accuracy.md gives 7.3 % of the 1.01 km for this configuration.
file(READ "${WORK_DIR}/rav4/summary.json" summary)
string(JSON compared GET "${summary}" truth compared)
string(JSON final_percent GET "${summary}" truth final_horizontal_percent_of_distance)
if(compared LESS 5800 OR final_percent GREATER 10)
  fail("the RAV4 replay compared ${compared} solutions with the truth, final error ${final_percent} %")
endif()

# The default configuration names /usr/share/navgw: pointed at the scratch root, it loads, and navgw sim finds
# its default DBC (vehicle_sensors.dbc) from the installed binary, not from a source tree.
run("navgw sim" "${navgw}" sim urban --duration 30 --out-log "${WORK_DIR}/drive.log" --truth "${WORK_DIR}/truth.csv")
file(READ "${root}/etc/navgw/navgw.toml" config)
string(REPLACE "\"/usr/share/navgw/" "\"${share}/" config "${config}")
string(REPLACE "\"/var/lib/navgw/" "\"${WORK_DIR}/state/" config "${config}")
file(WRITE "${WORK_DIR}/navgw.toml" "${config}")
run("navgw replay with the default configuration" "${navgw}" replay --config "${WORK_DIR}/navgw.toml"
    "${WORK_DIR}/drive.log" --truth "${WORK_DIR}/truth.csv" --out "${WORK_DIR}/default")
file(READ "${WORK_DIR}/default/summary.json" summary)
string(JSON compared GET "${summary}" truth compared)
string(JSON final_m GET "${summary}" truth horizontal_m final)
if(compared LESS 2500 OR final_m GREATER 2)
  fail("the simulated drive with the default configuration: ${compared} solutions compared, final error ${final_m} m")
endif()

# ---- the maintainer scripts: dpkg installs into a second scratch root with an empty database; with
# --force-script-chrootless the scripts get DPKG_ROOT, so they and deb-systemd-helper act inside it and the
# running system is untouched. Reinstalling the package is the upgrade path of the scripts (configure with
# the old version) and of the conffile. ----
set(target "${WORK_DIR}/target")
file(MAKE_DIRECTORY "${target}/var/lib/dpkg/updates" "${target}/var/lib/dpkg/info")
file(TOUCH "${target}/var/lib/dpkg/status")
set(dpkg dpkg "--root=${target}" --force-script-chrootless --force-depends --force-not-root)
set(wants "${target}/etc/systemd/system/multi-user.target.wants/navgw.service")
set(state "${target}/var/lib/navgw/state.toml")
run("dpkg --install" ${dpkg} --install "${deb}")
if(NOT IS_SYMLINK "${wants}")
  fail("the installation did not enable navgw.service (no ${wants})")
endif()
file(APPEND "${target}/etc/navgw/navgw.toml" "# edited on the target\n")
file(WRITE "${state}" "the state file\n")
run("dpkg --install (upgrade)" ${dpkg} --install "${deb}")
file(READ "${target}/etc/navgw/navgw.toml" config)
if(NOT config MATCHES "# edited on the target\n$" OR NOT EXISTS "${state}" OR NOT IS_SYMLINK "${wants}")
  fail("the upgrade lost the edited configuration, the state file or the enabled unit")
endif()
run("dpkg --remove" ${dpkg} --remove navgw)
if(EXISTS "${target}/usr/bin/navgw" OR NOT EXISTS "${target}/etc/navgw/navgw.toml" OR NOT EXISTS "${state}")
  fail("dpkg --remove must remove the program and keep the configuration and the state")
endif()
run("dpkg --purge" ${dpkg} --purge navgw)
if(EXISTS "${target}/etc/navgw/navgw.toml" OR EXISTS "${state}" OR IS_SYMLINK "${wants}")
  fail("dpkg --purge left the configuration, the state or the enabled unit")
endif()

run("lintian" lintian --fail-on error --tag-display-limit 0 "${deb}")
message(STATUS "lintian:\n${run_output}")
message(STATUS "${deb}: ${files}")
