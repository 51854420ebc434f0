# Tests of the learning layer (spec §5): approximator kinds, the optimiser, weight files.
find_package(Catch2 2.13 REQUIRED)
include(Catch)
# The weight-file tests read and craft files with nlohmann-json too.
find_package(nlohmann_json 3 REQUIRED)

add_executable(ces_learn_tests
  # --- ces_learn_tests sources (add further test_*.cpp files here) ---
  test_approximators.cpp
  test_optimizer.cpp
  test_weights.cpp
  test_weights_robust.cpp
  test_user_kind.cpp
  # --- end of ces_learn_tests sources ---
)
target_link_libraries(ces_learn_tests PRIVATE ces::runtime ces_catch_main nlohmann_json::nlohmann_json)
target_compile_options(ces_learn_tests PRIVATE -Wall -Wextra)
catch_discover_tests(ces_learn_tests TEST_PREFIX "learn: " EXTRA_ARGS -w NoTests)

# A real crash during a save: a child process saves a large weight set over and over and is
# killed with SIGKILL at varying moments; the file must always load as one complete save.
add_executable(ces_learn_kill_save kill_save.cpp)
target_link_libraries(ces_learn_kill_save PRIVATE ces::runtime)
target_compile_options(ces_learn_kill_save PRIVATE -Wall -Wextra)
add_test(NAME "learn: a save killed mid-way leaves the old or the new complete file"
         COMMAND ces_learn_kill_save ${CMAKE_CURRENT_BINARY_DIR}/kill_save_dir)
set_tests_properties("learn: a save killed mid-way leaves the old or the new complete file"
                     PROPERTIES TIMEOUT 300)
# Building ces_learn_tests builds the crash test too, so `--target ces_learn_tests` is enough
# before `ctest -R learn`.
add_dependencies(ces_learn_tests ces_learn_kill_save)

# Gradient checks against finite differences of the exact expected loss for the operation
# classes tests/runtime/test_learning.cpp does not cover (lifted functions, truncation,
# resampling, loop iterations, assignment). The source lives beside the runtime tests; it is
# built here, as its own executable, so the runtime test list stays as it is.
add_executable(ces_gradient_tests ../runtime/test_gradients_more.cpp)
target_include_directories(ces_gradient_tests PRIVATE ../runtime)
target_link_libraries(ces_gradient_tests PRIVATE ces::runtime ces_catch_main)
target_compile_options(ces_gradient_tests PRIVATE -Wall -Wextra)
catch_discover_tests(ces_gradient_tests TEST_PREFIX "gradient: " EXTRA_ARGS -w NoTests)
