# ces-mcl end to end (docs/localization.md): a short real log localized in each mode, the same
# seed giving the same outputs, and bad input refused with file and line and no report.
if(NOT TARGET ces_mcl)
  return()
endif()
set(_log ${PROJECT_SOURCE_DIR}/data/radish/short/intel-first150.log.gz)
set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run_mcl.cmake)
set(_out ${CMAKE_CURRENT_BINARY_DIR})

# Tracking with the default particle count: the issue's bar (RMSE <= 0.15 m, never 1 m off).
add_test(NAME "mcl: tracking a real log (intel, first 150 scans)"
         COMMAND ${CMAKE_COMMAND} -DMCL=$<TARGET_FILE:ces_mcl> -DOUT=${_out}/tracking
                 "-DARGS=--log;${_log};--mode;tracking;--seed;11"
                 -DMAX_RMSE=0.15 -DMAX_ERROR=1.0 -DMAX_LOST=0 -P ${_run})
add_test(NAME "mcl: the same seed gives the same trajectory"
         COMMAND ${CMAKE_COMMAND} -DMCL=$<TARGET_FILE:ces_mcl> -DOUT=${_out}/same
                 "-DARGS=--log;${_log};--mode;tracking;--seed;5;--particles;500"
                 -DTWICE=ON -P ${_run})
# Global localization on a short log: converges (the whole log is the first 30% of a long one).
add_test(NAME "mcl: global localization converges on a real log"
         COMMAND ${CMAKE_COMMAND} -DMCL=$<TARGET_FILE:ces_mcl> -DOUT=${_out}/global
                 "-DARGS=--log;${_log};--mode;global;--seed;3"
                 -DCONVERGED=ON -DMAX_LOST=0.05 -P ${_run})
add_test(NAME "mcl: --help lists the program's own flags"
         COMMAND $<TARGET_FILE:ces_mcl> --help)
set_tests_properties("mcl: --help lists the program's own flags" PROPERTIES
                     PASS_REGULAR_EXPRESSION "--log.*--odom-noise")
add_test(NAME "mcl: a missing --log is an error" COMMAND $<TARGET_FILE:ces_mcl>)
set_tests_properties("mcl: a missing --log is an error" PROPERTIES WILL_FAIL TRUE)

# Bad input: the message names the file and line, the exit status is not 0, no report is written.
set(_bad ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.cmake)
foreach(case truncated_gzip short_line missing_image negative_resolution)
  add_test(NAME "mcl: bad input (${case}) names file and line, writes no report"
           COMMAND ${CMAKE_COMMAND} -DMCL=$<TARGET_FILE:ces_mcl> -DCASE=${case} -DLOG=${_log}
                   -DWORK=${_out}/bad-${case} -P ${_bad})
endforeach()
set_tests_properties("mcl: tracking a real log (intel, first 150 scans)"
                     "mcl: global localization converges on a real log" PROPERTIES COST 30)

# The peer beside ces-mcl (scripts/mcl-compare.sh): both filters on the short log, the same
# options, compare.json with both reports; MRPT configured as docs/localization.md says tracks it.
if(TARGET ces_mrpt_mcl)
  add_test(NAME "mcl: ces-mcl and the MRPT peer side by side on a real log"
           COMMAND ${CMAKE_COMMAND} -DSCRIPT=${PROJECT_SOURCE_DIR}/scripts/mcl-compare.sh
                   -DCES_MCL=$<TARGET_FILE:ces_mcl> -DMRPT_MCL=$<TARGET_FILE:ces_mrpt_mcl>
                   -DLOG=${_log} -DOUT=${_out}/compare -P ${CMAKE_CURRENT_SOURCE_DIR}/compare.cmake)
  set_tests_properties("mcl: ces-mcl and the MRPT peer side by side on a real log" PROPERTIES
                       COST 30)
endif()
