# End-to-end test of the real `navgw dbc decode` binary on a small log: the first 400 lines of the RAV4
# log (written into the build tree), read once as a file and once from stdin.
# Run with: cmake -DNAVGW=<navgw executable> -DDATA=<shared data dir> -DOUT=<build-tree dir> -P dbc_decode_cli.cmake
# Expectations were derived independently of navgw: the frame counts with awk over the log and the DBC's
# BO_ lines, the wheel speeds by hand from the payload (0x25B5 * 0.01 - 67.67 = 28.86 km/h).
set(dbc "${DATA}/comma2k19_rav4/toyota_rav4_2017.dbc")
file(MAKE_DIRECTORY "${OUT}")
file(STRINGS "${DATA}/comma2k19_rav4/can.log" lines LIMIT_COUNT 400)
list(JOIN lines "\n" text)
set(small_log "${OUT}/small.log")
file(WRITE "${small_log}" "${text}\n")

function(fail what)
  message(FATAL_ERROR "navgw dbc decode: ${what}")
endfunction()

execute_process(COMMAND "${NAVGW}" dbc decode --bus "can0=${dbc}" --checksum toyota "${small_log}"
                OUTPUT_VARIABLE from_file ERROR_VARIABLE err_file RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  fail("exit status ${rc} reading a file: ${err_file}")
endif()
execute_process(COMMAND "${NAVGW}" dbc decode --bus "can0=${dbc}" --checksum toyota -
                INPUT_FILE "${small_log}" OUTPUT_VARIABLE from_stdin ERROR_VARIABLE err_stdin RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  fail("exit status ${rc} reading stdin: ${err_stdin}")
endif()
if(NOT from_file STREQUAL from_stdin)
  fail("stdin and file input give different output")
endif()

# The summary on stderr: 400 frames, 109 of them can0 frames with an id the DBC lists.
if(NOT err_file MATCHES "navgw dbc decode: 400 frames: 109 decoded")
  fail("unexpected summary: ${err_file}")
endif()

# Every output line is one JSON object; 109 of them, 14 WHEEL_SPEEDS, none with an E2E error.
string(REGEX REPLACE "\n$" "" body "${from_file}")
string(REPLACE "\n" ";" objects "${body}")
list(LENGTH objects count)
if(NOT count EQUAL 109)
  fail("expected 109 lines, got ${count}")
endif()
set(wheel_frames 0)
foreach(object IN LISTS objects)
  string(JSON name ERROR_VARIABLE json_error GET "${object}" name)
  if(json_error)
    fail("not a JSON object (${json_error}): ${object}")
  endif()
  string(JSON bus GET "${object}" bus)
  if(NOT bus STREQUAL "can0")
    fail("a frame of bus ${bus} was decoded with the can0 DBC: ${object}")
  endif()
  if(object MATCHES "\"(checksum|counter|e2e): ")
    fail("E2E error on a real frame: ${object}")
  endif()
  if(name STREQUAL "WHEEL_SPEEDS")
    math(EXPR wheel_frames "${wheel_frames} + 1")
  endif()
endforeach()
if(NOT wheel_frames EQUAL 14)
  fail("expected 14 WHEEL_SPEEDS frames, got ${wheel_frames}")
endif()

# The first WHEEL_SPEEDS frame, (46408.589503) can0 0AA#25B525B525A0258D, field by field.
string(REGEX MATCH "{\"t\":46408.589503,[^\n]*" first_wheels "${from_file}")
string(JSON id GET "${first_wheels}" id)
string(JSON extended GET "${first_wheels}" extended)
# (string(JSON) returns numbers re-printed with 17 digits, so the values are checked in the text itself.)
if(NOT id EQUAL 170 OR NOT extended STREQUAL "OFF" OR NOT first_wheels MATCHES "\"WHEEL_SPEED_FR\":28.86,"
   OR NOT first_wheels MATCHES "\"WHEEL_SPEED_FL\":28.86,")
  fail("first WHEEL_SPEEDS frame decoded wrongly: ${first_wheels}")
endif()
message(STATUS "navgw dbc decode: ${count} JSON lines checked")
