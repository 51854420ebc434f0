# Tests of the CES examples (included by tests/translate/CMakeLists.txt).
add_test(NAME "example: expectation" COMMAND ces_expectation)
set_tests_properties("example: expectation" PROPERTIES PASS_REGULAR_EXPRESSION "^expectation: 1\\.7\n$")
add_test(NAME "example: type-I x * y" COMMAND ces_type_one)
set_tests_properties("example: type-I x * y" PROPERTIES PASS_REGULAR_EXPRESSION
  "^type-I x \\* y: {{1, 0\\.1}, {2, 0\\.5}, {4, 0\\.4}}\ntype-II multiply\\(x, y\\): {{1, 0\\.2}, {2, 0\\.8}}\n$")
add_test(NAME "example: problock" COMMAND ces_problock)
set_tests_properties("example: problock" PROPERTIES PASS_REGULAR_EXPRESSION
  "^problock: {{0, 0\\.4}, {6, 0\\.12}, {7, 0\\.48}}\n$")
add_test(NAME "example: dependence" COMMAND ces_dependence)
set_tests_properties("example: dependence" PROPERTIES PASS_REGULAR_EXPRESSION
  "^inside a problock: {{0, 1}}\noutside: {{-10, 0\\.24}, {0, 0\\.52}, {10, 0\\.24}}\n$")
add_test(NAME "example: orientation" COMMAND ces_orientation --seed 7)
set_tests_properties("example: orientation" PROPERTIES PASS_REGULAR_EXPRESSION
  "P\\(thetaLocal > pi/2\\) = 0\\.50\nP\\(0 <= alpha < pi\\) = 1\\.00\n")
# The same --seed gives the same output, bit for bit; an unknown flag is an error.
add_test(NAME "example: same seed, same output"
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:ces_orientation>
                 -P ${CMAKE_CURRENT_LIST_DIR}/same_seed.cmake)
add_test(NAME "example: unknown flag" COMMAND ces_problock --no-such-flag)
set_tests_properties("example: unknown flag" PROPERTIES WILL_FAIL TRUE)
add_test(NAME "example: --help" COMMAND ces_problock --help)
set_tests_properties("example: --help" PROPERTIES PASS_REGULAR_EXPRESSION "--seed.*--samples.*--train")
# Paper §3.2: a plain turn command computed from an expectation learns with .train().
add_test(NAME "example: wall" COMMAND ces_wall --seed 3)
set_tests_properties("example: wall" PROPERTIES PASS_REGULAR_EXPRESSION "learned: yes\n")
