# The repository is self-contained: a clone of its HEAD, in a fresh directory with nothing beside it,
# configures, builds and passes the real-data tests (those reading testdata/). Uncommitted changes are not
# in the clone, by design: this checks what a user gets.
#
# Run with: cmake -DSOURCE_DIR=<checkout> -DWORK_DIR=<fresh dir in the build tree> -DGENERATOR=<generator>
#                 -DCXX_COMPILER=<compiler> [-DLAUNCHER=<compiler launcher>] -DTARGETS=<t1,t2,...>
#                 -DTESTS=<ctest regex> -DJOBS=<n> -P SelfContainedClone.cmake
# TESTS is an alternation (A|B|C); every alternative must select at least one test of the clone, so a
# renamed test shows up here instead of silently dropping out. The compiler cache is reused: LAUNCHER, or
# ccache when CCACHE_DIR is set in the environment; the clone's build directory sits at the same depth
# below its source as <checkout>/build/<name>, so CCACHE_BASEDIR maps both to the same relative paths.
function(fail what)
  message(FATAL_ERROR "self-contained clone: ${what}")
endfunction()

function(run)  # run(<description> COMMAND ...): the command's output is shown only when it fails
  cmake_parse_arguments(ARG "" "" "COMMAND" ${ARGN})
  execute_process(COMMAND ${ARG_COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    fail("${ARGV0} failed (exit ${rc}):\n${out}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(clone "${WORK_DIR}/navgw")
set(build "${clone}/build/clone")

run("git rev-parse" COMMAND git -C "${SOURCE_DIR}" rev-parse HEAD)
string(STRIP "${run_output}" head)
run("git clone" COMMAND git clone --quiet --no-checkout "${SOURCE_DIR}" "${clone}")
run("git checkout ${head}" COMMAND git -C "${clone}" checkout --quiet --detach "${head}")
message(STATUS "cloned ${SOURCE_DIR} at ${head} into ${clone}")

# No file may name a sibling data directory or this machine's absolute paths (the patterns are written so
# that they do not match this file itself).
execute_process(COMMAND git -C "${clone}" grep -n -I -E "[.][.]/shared/|/wor[k]/" RESULT_VARIABLE rc
                OUTPUT_VARIABLE hits)
if(rc EQUAL 0)
  fail("files refer to data outside the repository:\n${hits}")
endif()

set(configure_args -S "${clone}" -B "${build}" -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=Release
                   "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" -DNAVGW_BUILD_BENCHMARKS=OFF)
if(NOT LAUNCHER AND DEFINED ENV{CCACHE_DIR})
  find_program(LAUNCHER ccache)
endif()
if(LAUNCHER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER}")
endif()
run("configure" COMMAND "${CMAKE_COMMAND}" ${configure_args})
string(REPLACE "," ";" targets "${TARGETS}")
run("build" COMMAND nice -n 19 "${CMAKE_COMMAND}" --build "${build}" -j "${JOBS}" --target ${targets})

run("ctest -N" COMMAND "${CMAKE_COMMAND}" -E chdir "${build}" ctest -N -R "${TESTS}")
string(REPLACE "|" ";" alternatives "${TESTS}")
foreach(alternative IN LISTS alternatives)
  if(NOT run_output MATCHES "Test +#[0-9]+: [^\n]*${alternative}")
    fail("no test of the clone matches '${alternative}' (renamed? update the list in CMakeLists.txt)")
  endif()
endforeach()
execute_process(COMMAND ctest --test-dir "${build}" -R "${TESTS}" --no-tests=error --output-on-failure -j "${JOBS}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
message("${out}")
if(NOT rc EQUAL 0)
  fail("the real-data tests failed in the clone (exit ${rc})")
endif()
