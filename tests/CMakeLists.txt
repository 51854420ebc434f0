find_package(Catch2 2.13 REQUIRED)
include(Catch)

# The test code itself (not the runtime it tests, which keeps the build type's flags) is built
# with less optimisation and line tables only: the tests' own loops are not what they measure,
# and Catch2's assertion macros make each test file costly to optimise. The asan preset builds
# it unoptimised: the sanitizers then still check the test side, at half the compile time.
set(CES_TEST_CODE_OPTIONS "-O1;-g1" CACHE STRING
    "Compile options of the test code in RelWithDebInfo builds (the runtime keeps the build type's)")
if(CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo")
  add_compile_options(${CES_TEST_CODE_OPTIONS})
endif()

# Catch2's main(), once for all test executables (they link ces_catch_main): the single header's
# runner is the slowest file of the suite to compile; it needs no debug information.
add_library(ces_catch_main OBJECT catch_main.cpp)
target_link_libraries(ces_catch_main PUBLIC Catch2::Catch2)
target_compile_options(ces_catch_main PRIVATE -g0)

# Runtime unit and statistical tests (Catch2, one CTest test per test case).
add_executable(ces_runtime_tests
  runtime/test_determinism.cpp
  runtime/test_draws.cpp
  runtime/test_errors.cpp
  runtime/test_exact.cpp
  runtime/test_gaussian.cpp
  runtime/test_gaussian_mixture.cpp
  runtime/test_gaussian_nd.cpp
  runtime/test_isa.cpp
  runtime/test_learning.cpp
  runtime/test_likelihood.cpp
  runtime/test_paper.cpp
  runtime/test_pose.cpp
  runtime/test_problock.cpp
  runtime/test_statistics.cpp
  runtime/test_threads.cpp
  runtime/test_vector_math.cpp
)
target_link_libraries(ces_runtime_tests PRIVATE ces::runtime ces_catch_main)
target_compile_options(ces_runtime_tests PRIVATE -Wall -Wextra)
# -w NoTests: a test name that matches nothing is a failure, not a silent pass.
catch_discover_tests(ces_runtime_tests TEST_PREFIX "runtime: " EXTRA_ARGS -w NoTests)

# CES_SAMPLES and CES_SEED are read at start-up; malformed values are refused with a message.
add_executable(ces_env_probe runtime/env_probe.cpp)
target_link_libraries(ces_env_probe PRIVATE ces::runtime)
add_test(NAME "runtime: CES_SAMPLES and CES_SEED are read" COMMAND ces_env_probe)
set_tests_properties("runtime: CES_SAMPLES and CES_SEED are read" PROPERTIES
  ENVIRONMENT "CES_SAMPLES=123;CES_SEED=77" PASS_REGULAR_EXPRESSION "^samples=123 seed=77 size=123")
add_test(NAME "runtime: a malformed CES_SAMPLES is refused" COMMAND ces_env_probe)
set_tests_properties("runtime: a malformed CES_SAMPLES is refused" PROPERTIES
  ENVIRONMENT "CES_SAMPLES=12abc" WILL_FAIL TRUE)
add_test(NAME "runtime: a malformed CES_SAMPLES names the variable" COMMAND ces_env_probe)
set_tests_properties("runtime: a malformed CES_SAMPLES names the variable" PROPERTIES
  ENVIRONMENT "CES_SAMPLES=12abc" PASS_REGULAR_EXPRESSION "error: CES_SAMPLES='12abc' is not a whole number")
add_test(NAME "runtime: CES_THREADS is read" COMMAND ces_env_probe)
set_tests_properties("runtime: CES_THREADS is read" PROPERTIES
  ENVIRONMENT "CES_THREADS=3" PASS_REGULAR_EXPRESSION "threads=3")
add_test(NAME "runtime: a malformed CES_THREADS names the variable" COMMAND ces_env_probe)
set_tests_properties("runtime: a malformed CES_THREADS names the variable" PROPERTIES
  ENVIRONMENT "CES_THREADS=0" PASS_REGULAR_EXPRESSION "error: CES_THREADS='0' is not a whole number")
# CES_ISA forces a kernel path (docs/runtime.md, "What is reproducible where"): scalar runs on
# every x86-64 CPU with FMA; avx512 either runs or is refused by name on a CPU without AVX-512F.
add_test(NAME "runtime: CES_ISA=scalar is read" COMMAND ces_env_probe)
set_tests_properties("runtime: CES_ISA=scalar is read" PROPERTIES
  ENVIRONMENT "CES_ISA=scalar" PASS_REGULAR_EXPRESSION "isa=scalar|error: CES_ISA=scalar: this CPU cannot run it")
add_test(NAME "runtime: CES_ISA=avx512 runs or names what the CPU lacks" COMMAND ces_env_probe)
set_tests_properties("runtime: CES_ISA=avx512 runs or names what the CPU lacks" PROPERTIES
  ENVIRONMENT "CES_ISA=avx512" PASS_REGULAR_EXPRESSION "isa=avx512|error: CES_ISA=avx512: this CPU cannot run it \\(it needs x86-64 with AVX-512F\\)")
add_test(NAME "runtime: an unknown CES_ISA names the variable" COMMAND ces_env_probe)
set_tests_properties("runtime: an unknown CES_ISA names the variable" PROPERTIES
  ENVIRONMENT "CES_ISA=sse9" PASS_REGULAR_EXPRESSION "error: CES_ISA='sse9' is not one of avx512, avx2, scalar")

# The kernel density estimate's values (runtime/kde_compare.cpp): written, then computed again and
# compared bit for bit; the same program compares two builds.
add_executable(ces_kde_compare runtime/kde_compare.cpp)
target_link_libraries(ces_kde_compare PRIVATE ces::runtime)
target_include_directories(ces_kde_compare PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
add_test(NAME "runtime: kde values written"
         COMMAND ces_kde_compare write ${CMAKE_CURRENT_BINARY_DIR}/kde_values.bin)
set_tests_properties("runtime: kde values written" PROPERTIES FIXTURES_SETUP kde_values)
add_test(NAME "runtime: kde values the same when computed again"
         COMMAND ces_kde_compare compare ${CMAKE_CURRENT_BINARY_DIR}/kde_values.bin)
set_tests_properties("runtime: kde values the same when computed again" PROPERTIES
                     FIXTURES_REQUIRED kde_values)

# The installed package, used by a separate project (as fmt's find-package test does).
add_test(NAME "package: install"
         COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${CMAKE_CURRENT_BINARY_DIR}/installed)
set_tests_properties("package: install" PROPERTIES FIXTURES_SETUP ces_installed)
add_test(NAME "package: consumer builds and runs"
         COMMAND ${CMAKE_CTEST_COMMAND}
                 --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer
                 --build-generator ${CMAKE_GENERATOR}
                 --build-options -DCMAKE_PREFIX_PATH=${CMAKE_CURRENT_BINARY_DIR}/installed
                                 -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
                                 -DCES_EXPECT_ROS=$<TARGET_EXISTS:ces_ros>
                 --test-command ${CMAKE_CTEST_COMMAND} --output-on-failure)
set_tests_properties("package: consumer builds and runs" PROPERTIES FIXTURES_REQUIRED ces_installed)
# The installed ces-sweep finds its package (share/ces/python/ces_sweep) and every part of it
# imports: --help loads them all.
add_test(NAME "package: the installed ces-sweep runs"
         COMMAND ${CMAKE_CURRENT_BINARY_DIR}/installed/${CMAKE_INSTALL_BINDIR}/ces-sweep --help)
set_tests_properties("package: the installed ces-sweep runs" PROPERTIES FIXTURES_REQUIRED ces_installed)

# Tests of runtime parts that live in their own folders.
add_subdirectory(layers)   # includes point down the runtime's layers
add_subdirectory(sim)      # the robot layer and the corridor simulator
add_subdirectory(learn)    # approximators, training, weight files
add_subdirectory(peer)     # the MRPT particle filter side by side (when the peers are built)
add_subdirectory(datasets) # labelled CSV files, predictions

add_subdirectory(localization) # ces::localization: logs, maps, the likelihood field

# Robot programs from spec §6, compiled by cesc and run in the simulator.
if(TARGET cesc)
  add_subdirectory(programs)
endif()

# Replaying a run to a cycle, and gdb at the replay's stop (docs/debugging.md).
if(TARGET cesc)
  add_subdirectory(replay)
endif()

# The ROS backend (docs/ros.md): conversions everywhere, the ROS runs when ROS is installed.
add_subdirectory(ros)

# ces-mcl end to end (needs cesc and the localization library).
add_subdirectory(mcl)

# ces-view: its command line and its page in headless chromium (when node is found).
add_subdirectory(viewer)

# ces-sweep end to end: the mail robot's cells locally and through a one-node Slurm.
add_subdirectory(sweep)

# cesc's golden-file translation tests (tests/translate, owned by the compiler).
if(TARGET cesc)
  add_subdirectory(translate)
endif()
add_subdirectory(compiler)  # cesc lexer unit tests (they return early without cesc)
