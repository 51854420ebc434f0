# Runs a translated test program and compares its standard output with NAME.stdout.
#   -DEXE=<program> -DWANT=<NAME.stdout> [-DARGS=...]
cmake_minimum_required(VERSION 3.25)
separate_arguments(args UNIX_COMMAND "${ARGS}")
execute_process(COMMAND "${EXE}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE got ERROR_VARIABLE err)
file(READ "${WANT}" want)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} exited with ${rc}:\n${err}")
endif()
if(NOT got STREQUAL want)
  message(FATAL_ERROR "output differs:\n--- want\n${want}--- got\n${got}")
endif()
