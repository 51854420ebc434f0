# Replaying a run (docs/debugging.md, "Replaying a run"): snapshots recorded, a replay to a cycle
# or a time reproducing the recorded output exactly, bad snapshot directories refused, and a gdb
# session stopped at the replay's stop printing a prob<> through the installed printer.
find_package(Python3 COMPONENTS Interpreter REQUIRED)

# -g -O0: the gdb test prints the program's variables.
add_ces_executable(ces_replay_small replay_small.ces)
target_compile_options(ces_replay_small PRIVATE -g -O0)

add_test(NAME "replay: a small program replayed to a cycle prints the recorded lines; bad snapshots are refused"
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/replay_runs.py small
                 $<TARGET_FILE:ces_replay_small> ${CMAKE_CURRENT_BINARY_DIR}/small)

find_program(CES_GDB gdb)
if(CES_GDB)
  add_test(NAME "replay: gdb stops a replay in the .ces file and prints a prob<> with the CES printer"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/replay_gdb.py ${CES_GDB}
                   $<TARGET_FILE:ces_replay_small> ${PROJECT_SOURCE_DIR}/runtime/share/ces/gdb/ces_printers.py
                   ${CMAKE_CURRENT_BINARY_DIR}/gdb)
  # On samples (CES_PARAMETRIC=0): the printer's statistics of samples and weights are what the
  # test compares; a Gaussian-form prob prints its parameters (docs/debugging.md).
  set_tests_properties("replay: gdb stops a replay in the .ces file and prints a prob<> with the CES printer"
                       PROPERTIES ENVIRONMENT CES_PARAMETRIC=0)
endif()

if(TARGET mail)
  add_test(NAME "replay: the mail robot replayed to a cycle and to a time writes the recorded trace rows"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/replay_runs.py mail
                   $<TARGET_FILE:mail> ${CMAKE_CURRENT_BINARY_DIR}/mail)
  set_tests_properties("replay: the mail robot replayed to a cycle and to a time writes the recorded trace rows"
                       PROPERTIES COST 40)
endif()

if(TARGET ces_mcl)
  add_test(NAME "replay: ces-mcl on a log, in each mode, replayed to a cycle writes the recorded trace rows"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/replay_runs.py mcl
                   $<TARGET_FILE:ces_mcl> ${CMAKE_CURRENT_BINARY_DIR}/mcl
                   ${PROJECT_SOURCE_DIR}/data/radish/short/intel-first150.log.gz)
  set_tests_properties("replay: ces-mcl on a log, in each mode, replayed to a cycle writes the recorded trace rows"
                       PROPERTIES COST 30)
endif()
