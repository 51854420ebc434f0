# The driver's failure modes: one clear line on standard error, exit status 1, no output.
#   -DCESC=<cesc> -DSRC_DIR=<tests/translate> -DOUT_DIR=<scratch>
file(MAKE_DIRECTORY "${OUT_DIR}")
function(expect_failure what pattern)
  execute_process(COMMAND "${CESC}" ${ARGN} WORKING_DIRECTORY "${SRC_DIR}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 1)
    message(FATAL_ERROR "${what}: exit ${rc}, expected 1")
  endif()
  if(NOT err MATCHES "^cesc: error: ${pattern}\n$")
    message(FATAL_ERROR "${what}: expected one line 'cesc: error: ${pattern}', got:\n${err}")
  endif()
  if(NOT out STREQUAL "")
    message(FATAL_ERROR "${what}: wrote to standard output:\n${out}")
  endif()
endfunction()
expect_failure("missing input" "cannot read 'no_such_file.ces': No such file or directory"
               no_such_file.ces -o "${OUT_DIR}/x.cpp")
expect_failure("unwritable output"
               "cannot write '/nonexistent-dir/x.cpp': cannot create '/nonexistent-dir/[^']*' \\(No such file or directory\\)"
               paper_problock.ces -o /nonexistent-dir/x.cpp)
expect_failure("bad flag" "The following argument was not expected: --bogus \\(see cesc --help\\)"
               --bogus paper_problock.ces)
expect_failure("--entry not an identifier" "--entry 'a-b': not an identifier other than main"
               paper_problock.ces --entry a-b -o "${OUT_DIR}/x.cpp")
expect_failure("--entry main" "--entry 'main': not an identifier other than main"
               paper_problock.ces --entry main -o "${OUT_DIR}/x.cpp")
expect_failure("no input" "input is required \\(see cesc --help\\)")
expect_failure("bad compiler argument after --" "unsupported option '--bogus-clang-flag'"
               paper_problock.ces -o "${OUT_DIR}/x.cpp" -- --bogus-clang-flag)
if(EXISTS "${OUT_DIR}/x.cpp")
  message(FATAL_ERROR "an output file was left behind")
endif()
# -o - writes the translation to standard output; extra arguments after -- reach the front end.
execute_process(COMMAND "${CESC}" paper_problock.ces -o - -- -DUNUSED_MACRO=1
                WORKING_DIRECTORY "${SRC_DIR}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(READ "${SRC_DIR}/paper_problock.expect" want)
if(NOT rc EQUAL 0 OR NOT out STREQUAL want OR NOT err STREQUAL "")
  message(FATAL_ERROR "-o -: exit ${rc}, stderr:\n${err}")
endif()
# A -D after -- is seen by the analysis: this program only compiles with it.
file(WRITE "${OUT_DIR}/needs_define.ces" "int main() { prob<int> a = VALUE; return int(double(a)) - 3; }\n")
execute_process(COMMAND "${CESC}" needs_define.ces -o - -- -DVALUE=3
                WORKING_DIRECTORY "${OUT_DIR}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "-- -DVALUE=3 did not reach the front end:\n${err}")
endif()
execute_process(COMMAND "${CESC}" needs_define.ces -o - WORKING_DIRECTORY "${OUT_DIR}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "needs_define.ces:1:28: error: use of undeclared identifier 'VALUE'")
  message(FATAL_ERROR "an undeclared name was not reported at its .ces location:\n${err}")
endif()
