# Checks that the record layout static_asserts (host/src/objects/record_layout.hpp)
# guard object_records.h: the header as it is compiles, and the same header
# with a field added to FenceRecord (its FENCE_RECORD_FLOATS left as it was)
# does not. Usage:
#   cmake -DCXX=... -DSOURCE_DIR=... -DWORK=... -P record_layout_probe.cmake
set(header ${SOURCE_DIR}/host/include/accumcl/object_records.h)
set(probe ${SOURCE_DIR}/tests/objects/record_layout_probe.cpp)
file(READ ${header} text)

function(try_probe dir out_result)
  execute_process(
    COMMAND ${CXX} -std=c++20 -fsyntax-only -I${dir} -I${SOURCE_DIR}/host/src
            -I${SOURCE_DIR}/host/include ${probe}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${out_result} ${rc} PARENT_SCOPE)
  set(probe_log "${err}" PARENT_SCOPE)
endfunction()

# The header as it is, found first through an include directory of its own.
file(MAKE_DIRECTORY ${WORK}/good/accumcl)
file(WRITE ${WORK}/good/accumcl/object_records.h "${text}")
try_probe(${WORK}/good rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the record layout checks fail on the real header:\n${probe_log}")
endif()

# A field added to the fence's block.
string(REPLACE "float cos_a, sin_a, phase, period, slat_width, inv_period;"
               "float cos_a, sin_a, phase, period, slat_width, inv_period, added;" bad "${text}")
if(bad STREQUAL text)
  message(FATAL_ERROR "the probe did not find FenceRecord's fields to change")
endif()
file(MAKE_DIRECTORY ${WORK}/bad/accumcl)
file(WRITE ${WORK}/bad/accumcl/object_records.h "${bad}")
try_probe(${WORK}/bad rc)
if(rc EQUAL 0)
  message(FATAL_ERROR "a field added to FenceRecord without its count still compiles")
endif()
string(FIND "${probe_log}" "FENCE_RECORD_FLOATS" named)
if(named EQUAL -1)
  message(FATAL_ERROR "the failure does not name FENCE_RECORD_FLOATS:\n${probe_log}")
endif()
message(STATUS "record layout: the real header passes, an added field fails to compile")
