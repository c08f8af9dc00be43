# The real and reference data sets of the tests, benchmarks and examples live in the repository, in
# testdata/ (one folder per set, each with its licence and PROVENANCE.md). Files too large to keep plain
# are xz-compressed there. At configure time this module builds one data root in the build tree,
# NAVGW_TESTDATA = <build>/testdata, that mirrors testdata/: every file appears as a symbolic link to the
# source file and, beside each `name.xz`, its expansion `name` (xz-utils). Tests and benchmarks read only
# NAVGW_TESTDATA, so a set added to testdata/ (plain or compressed) is found the same way, with no CMake
# change. A glob, not a list: these are data files, not sources; an archive is expanded again when it is
# newer than its expansion.
set(NAVGW_TESTDATA_SOURCE "${PROJECT_SOURCE_DIR}/testdata")
set(NAVGW_TESTDATA "${PROJECT_BINARY_DIR}/testdata")

function(navgw_mirror_testdata)
  file(GLOB_RECURSE files LIST_DIRECTORIES false RELATIVE "${NAVGW_TESTDATA_SOURCE}" CONFIGURE_DEPENDS
       "${NAVGW_TESTDATA_SOURCE}/*")
  set(xz_program "")
  foreach(relative IN LISTS files)
    set(source "${NAVGW_TESTDATA_SOURCE}/${relative}")
    set(link "${NAVGW_TESTDATA}/${relative}")
    get_filename_component(dir "${link}" DIRECTORY)
    file(MAKE_DIRECTORY "${dir}")
    file(CREATE_LINK "${source}" "${link}" SYMBOLIC)
    if(NOT relative MATCHES "\\.xz$")
      continue()
    endif()
    # A changed archive re-runs the configure step, which expands it again.
    set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${source}")
    string(REGEX REPLACE "\\.xz$" "" expanded "${link}")
    if(EXISTS "${expanded}" AND NOT "${source}" IS_NEWER_THAN "${expanded}")
      continue()
    endif()
    if(NOT xz_program)
      find_program(NAVGW_XZ xz REQUIRED)
      set(xz_program "${NAVGW_XZ}")
    endif()
    # Into a temporary name first: an interrupted expansion never leaves a truncated file behind.
    execute_process(COMMAND "${xz_program}" --decompress --stdout "${source}" OUTPUT_FILE "${expanded}.part"
                    RESULT_VARIABLE rc ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "navgw: cannot expand testdata/${relative}: ${err}")
    endif()
    file(RENAME "${expanded}.part" "${expanded}")
  endforeach()
endfunction()
