# The paper's §2 examples written in CES, built with add_ces_executable() and run by the test
# suite, which checks the printed distributions exactly.
add_ces_executable(ces_expectation expectation.ces)
add_ces_executable(ces_type_one type_one.ces)
add_ces_executable(ces_problock problock.ces)
add_ces_executable(ces_dependence dependence.ces)
add_ces_executable(ces_orientation orientation.ces)

# Their tests are registered from tests/translate/CMakeLists.txt (examples/ is configured
# before enable_testing()): see tests.cmake next to this file.
add_ces_executable(ces_wall wall.ces)
