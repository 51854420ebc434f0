# Tests of the robot-side data layer (ces::datasets, runtime/src/datasets/): the labelled CSV
# reader's refusals and the predictions writer; and examples/wall_following.ces trained on a
# small slice of the project's real sonar data to a known accuracy.
find_package(Catch2 2.13 REQUIRED)
include(Catch)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)

set(wall_csv ${PROJECT_SOURCE_DIR}/data/uci-wall-following/sensor_readings_24.csv.gz)
add_executable(ces_datasets_tests test_labelled_csv.cpp)
target_link_libraries(ces_datasets_tests PRIVATE ces::datasets ces_catch_main
                      nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_compile_definitions(ces_datasets_tests PRIVATE CES_WALL_FOLLOWING_CSV="${wall_csv}")
target_compile_options(ces_datasets_tests PRIVATE -Wall -Wextra)
catch_discover_tests(ces_datasets_tests TEST_PREFIX "datasets: " EXTRA_ARGS -w NoTests)

# One training run to a known accuracy (examples/wall_following.ces on the first 2000 readings:
# 1500 to train, 10 epochs; 500 to test). Seed 1 gives 0.946 (seeds 2-6: 0.930-0.946); the bound
# is that less 4.5 binomial standard errors of a 500-reading test, sqrt(0.946 * 0.054 / 500) =
# 0.010, so 0.90. Always answering the slice's majority class gives 0.45 and logistic
# regression on the whole data 0.71: a net that stops learning fails. Both runs must agree bit for
# bit (seeds fixed). The whole comparison with scikit-learn (scripts/wall-following.sh, about
# ten minutes) is not in the suite.
if(TARGET wall_following)
  add_test(NAME "datasets: wall_following learns a slice of the real sonar data, reproducibly"
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:wall_following>
                   -DHELPER=${PROJECT_SOURCE_DIR}/scripts/wall-following.py -DCSV=${wall_csv}
                   -DDIR=${CMAKE_CURRENT_BINARY_DIR}/wall_slice -DMIN=0.90
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/wall_following_slice.cmake)
endif()
# Behind a flag: the whole comparison (-DCES_TEST_WALL_FOLLOWING=ON), into build/.../wall_following.
option(CES_TEST_WALL_FOLLOWING "Run scripts/wall-following.sh (CES beside scikit-learn) as a test" OFF)
if(CES_TEST_WALL_FOLLOWING AND TARGET wall_following)
  add_test(NAME "datasets: the whole wall-following comparison with scikit-learn"
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/wall-following.sh
                   ${CMAKE_CURRENT_BINARY_DIR}/wall_following --build ${PROJECT_BINARY_DIR})
  set_tests_properties("datasets: the whole wall-following comparison with scikit-learn"
                       PROPERTIES TIMEOUT 3600 COST 600)
endif()
