# The libraries as another project gets them: `cmake --install --component development` into a scratch
# prefix, then packaging/consumer built against it twice, with find_package(navgw CONFIG) and with
# pkg-config, and each program run (it checks its decode, mechanization and fusion results itself).
#
# Run with: cmake -DBUILD_DIR=<build tree> -DSOURCE_DIR=<navgw source> -DWORK_DIR=<fresh build-tree dir>
#                 -DGENERATOR=<generator> -DCXX_COMPILER=<compiler> -P InstallConsumer.cmake
function(run description)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install consumer: ${description} failed (exit ${rc}):\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
run("cmake --install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}" --component development)
set(consumer "${SOURCE_DIR}/packaging/consumer")

run("configure the consumer" "${CMAKE_COMMAND}" -S "${consumer}" -B "${WORK_DIR}/cmake" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
run("build the consumer" "${CMAKE_COMMAND}" --build "${WORK_DIR}/cmake")
run("the consumer (find_package)" "${WORK_DIR}/cmake/consumer")
message(STATUS "find_package: ${run_output}")

file(GLOB pc_dirs "${prefix}/lib*/pkgconfig" "${prefix}/lib/*/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "${pc_dirs}")
run("pkg-config" pkg-config --cflags --libs navgw-fusion navgw-can_protocol)
separate_arguments(flags UNIX_COMMAND "${run_output}")
run("compile with pkg-config" "${CXX_COMPILER}" "${consumer}/main.cpp" ${flags} -o "${WORK_DIR}/consumer-pc")
run("the consumer (pkg-config)" "${WORK_DIR}/consumer-pc")
message(STATUS "pkg-config: ${run_output}")
