# Bad input for ces-mcl: an error naming the file and line, exit status != 0, and no report.
#   cmake -DMCL=ces-mcl -DCASE=name -DLOG=short.log.gz -DWORK=dir -P bad_input.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(args --mode tracking --out ${WORK}/out)
if(CASE STREQUAL "truncated_gzip")
  # The first 20000 bytes of the gzip: the stream ends inside a line.
  execute_process(COMMAND head -c 20000 ${LOG} OUTPUT_FILE ${WORK}/cut.log.gz)
  list(APPEND args --log ${WORK}/cut.log.gz)
  set(expect "cut.log.gz:[0-9]+")
elseif(CASE STREQUAL "short_line")
  file(WRITE ${WORK}/short.log
       "PARAM robot_front_laser_max 50.0\n"
       "FLASER 5 1.0 1.0 1.0 1.0 1.0 0 0 0 0 0 0 1.0 host 1.0\n"
       "FLASER 5 1.0 1.0 1.0 0 0 0 0 0 0 2.0 host 2.0\n")
  list(APPEND args --log ${WORK}/short.log)
  set(expect "short.log:3")
elseif(CASE STREQUAL "missing_image")
  file(WRITE ${WORK}/map.yaml "image: nowhere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
             "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
  list(APPEND args --log ${LOG} --map ${WORK}/map.yaml)
  set(expect "map.yaml:1")
elseif(CASE STREQUAL "negative_resolution")
  file(WRITE ${WORK}/map.yaml "image: map.pgm\nresolution: -0.05\norigin: [0, 0, 0]\n"
             "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
  file(WRITE ${WORK}/map.pgm "P2\n2 2\n255\n0 254\n254 0\n")
  list(APPEND args --log ${LOG} --map ${WORK}/map.yaml)
  set(expect "map.yaml:2")
else()
  message(FATAL_ERROR "unknown case ${CASE}")
endif()
execute_process(COMMAND ${MCL} ${args} RESULT_VARIABLE status OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(status EQUAL 0)
  message(FATAL_ERROR "ces-mcl accepted bad input (${CASE}): ${out}")
endif()
if(NOT err MATCHES "${expect}")
  message(FATAL_ERROR "the error does not name '${expect}': ${err}")
endif()
if(EXISTS ${WORK}/out/report.json OR EXISTS ${WORK}/out/trajectory.csv)
  message(FATAL_ERROR "a report was written for bad input (${CASE})")
endif()
message(STATUS "refused as expected: ${err}")
