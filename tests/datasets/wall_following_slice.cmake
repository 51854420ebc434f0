# examples/wall_following.ces on a slice of the real sonar data: the first 2000 readings, the
# first 1500 to train (10 epochs, seed 1), the last 500 to test; run twice. Fails unless the
# accuracy reaches MIN and both runs give the same probabilities bit for bit.
# -DPROGRAM=... -DHELPER=scripts/wall-following.py -DCSV=... -DDIR=... -DMIN=...
file(REMOVE_RECURSE ${DIR})
foreach(step
    "split;${CSV};${DIR};--rows;2000;--test-fraction;0.25;--folds;0"
    "RUN;a" "RUN;b"
    "check;${DIR}/a.json;--min-accuracy;${MIN};--same-as;${DIR}/b.json")
  list(GET step 0 first)
  if(first STREQUAL "RUN")
    list(GET step 1 name)
    set(cmd ${PROGRAM} --train --seed 1 -- ${DIR}/chronological/train.csv
            ${DIR}/chronological/test.csv ${DIR}/${name}.json 10)
  else()
    set(cmd /usr/bin/python3 ${HELPER} ${step})
  endif()
  execute_process(COMMAND ${cmd} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${cmd}")
  endif()
endforeach()
