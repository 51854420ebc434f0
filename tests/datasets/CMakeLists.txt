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
