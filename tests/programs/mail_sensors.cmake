# examples/mail_sensors.ces (docs/mail-robot.md, "How it is trained"): on the trace of a short
# guided training run of mail it trains all five nets of the weight file (the sensor nets on the
# labelled scans, the gesture nets on the traced frames); it refuses to run without --train and
# names the line of a trace it cannot read.
#   cmake -DMAIL=... -DSENSORS=... -DDIR=... -P mail_sensors.cmake
set(weights ${DIR}/sensors.weights.json)
set(trace ${DIR}/sensors.train.trace)
file(REMOVE ${weights} ${trace})
execute_process(COMMAND ${MAIL} --train --time 60 --seed 3 --weights ${weights} --trace ${trace}
                RESULT_VARIABLE status ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "training run exited with ${status}: ${err}")
endif()
file(READ ${weights} before)
execute_process(COMMAND ${SENSORS} --train --seed 3 --weights ${weights} -- ${trace} 1
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0 OR NOT out MATCHES "trained netSonar, netX and netY on [0-9]+ labelled scans")
  message(FATAL_ERROR "mail_sensors exited with ${status}: ${out} ${err}")
endif()
file(READ ${weights} after)

function(entry text name out)
  string(JSON n LENGTH "${text}" approximators)
  math(EXPR last "${n} - 1")
  foreach(i RANGE ${last})
    string(JSON got GET "${text}" approximators ${i} name)
    if(got STREQUAL name)
      string(JSON value GET "${text}" approximators ${i} parameters)
      set(${out} "${value}" PARENT_SCOPE)
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "the weight file has no entry '${name}'")
endfunction()
# Every net is trained: the sensor nets on the labelled scans, the gesture nets on the traced
# frames; the input statistics of the gesture nets move with them.
foreach(name netSonar netX netY netLeft netRight)
  entry("${before}" ${name} a)
  entry("${after}" ${name} b)
  if(a STREQUAL b)
    message(FATAL_ERROR "mail_sensors left ${name} unchanged")
  endif()
endforeach()

execute_process(COMMAND ${SENSORS} --weights ${weights} -- ${trace}
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(status EQUAL 0 OR NOT err MATCHES "run it with --train")
  message(FATAL_ERROR "without --train: status ${status}, '${err}'")
endif()
file(WRITE ${DIR}/sensors.bad.trace "not a trace line\n")
execute_process(COMMAND ${SENSORS} --train --weights ${DIR}/sensors.bad.weights.json --
                        ${DIR}/sensors.bad.trace
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(status EQUAL 0 OR NOT err MATCHES "sensors.bad.trace:1: not a trace line")
  message(FATAL_ERROR "a bad trace: status ${status}, '${err}'")
endif()
message(STATUS "mail_sensors: trained the sensor and gesture nets on a trace")
