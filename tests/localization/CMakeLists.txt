# Tests of ces::localization (runtime/src/localization): CARMEN logs, map files, maps from logs,
# the likelihood field. Catch2, one CTest test per test case.
find_package(ZLIB REQUIRED) # the tests write gzip logs
find_package(PNG REQUIRED)  # and PNG map images

add_executable(ces_localization_tests
  test_carmen_log.cpp
  test_likelihood_field.cpp
  test_map_files.cpp
  test_map_from_log.cpp
  test_mcl_run.cpp
)
target_link_libraries(ces_localization_tests PRIVATE ces::localization ces_catch_main ZLIB::ZLIB
                      PNG::PNG)
target_compile_options(ces_localization_tests PRIVATE -Wall -Wextra)
# The project's copy of the real logs (data/README.md).
target_compile_definitions(ces_localization_tests PRIVATE
  CES_LOCALIZATION_DATA="${PROJECT_SOURCE_DIR}/data/radish")
# -w NoTests: a ctest entry whose name matches no test case fails instead of passing empty.
catch_discover_tests(ces_localization_tests TEST_PREFIX "localization: " EXTRA_ARGS -w NoTests)

# The figures of docs/localization.md (a measurement, not a test):
#   ces_localization_figures data/radish/*.log.gz
add_executable(ces_localization_figures localization_figures.cpp)
target_link_libraries(ces_localization_figures PRIVATE ces::localization)
target_compile_options(ces_localization_figures PRIVATE -Wall -Wextra)
