# examples/mail_supervised.ces (docs/mail-robot.md, "Trained on labelled scans"): on the trace of
# a short guided training run of Table 1 it retrains the three sensor nets of the weight file and
# keeps the two gesture nets byte for byte; it refuses to run without --train and names the line
# of a trace it cannot read.
#   cmake -DMAIL=... -DSUPERVISED=... -DDIR=... -P mail_supervised.cmake
set(weights ${DIR}/supervised.weights.json)
set(trace ${DIR}/supervised.train.trace)
file(REMOVE ${weights} ${trace})
execute_process(COMMAND ${MAIL} --train --time 60 --seed 3 --weights ${weights} --trace ${trace}
                RESULT_VARIABLE status ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "training run exited with ${status}: ${err}")
endif()
file(READ ${weights} before)
execute_process(COMMAND ${SUPERVISED} --train --seed 3 --weights ${weights} -- ${trace} 1
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0 OR NOT out MATCHES "trained netSonar, netX and netY on [0-9]+ labelled scans")
  message(FATAL_ERROR "mail_supervised exited with ${status}: ${out} ${err}")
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
foreach(name netSonar netX netY)
  entry("${before}" ${name} a)
  entry("${after}" ${name} b)
  if(a STREQUAL b)
    message(FATAL_ERROR "mail_supervised left ${name} unchanged")
  endif()
endforeach()
foreach(name netLeft netRight netLeft:inputs netRight:inputs)
  entry("${before}" ${name} a)
  entry("${after}" ${name} b)
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "mail_supervised changed ${name}")
  endif()
endforeach()

execute_process(COMMAND ${SUPERVISED} --weights ${weights} -- ${trace}
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(status EQUAL 0 OR NOT err MATCHES "run it with --train")
  message(FATAL_ERROR "without --train: status ${status}, '${err}'")
endif()
file(WRITE ${DIR}/supervised.bad.trace "not a trace line\n")
execute_process(COMMAND ${SUPERVISED} --train --weights ${DIR}/supervised.bad.weights.json --
                        ${DIR}/supervised.bad.trace
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(status EQUAL 0 OR NOT err MATCHES "supervised.bad.trace:1: not a trace line")
  message(FATAL_ERROR "a bad trace: status ${status}, '${err}'")
endif()
message(STATUS "mail_supervised: retrained the sensor nets, kept the gesture nets")
