# ces::datasets — reading labelled robot data (CSV, plain or gzip) and writing predictions
# (runtime/include/ces/datasets.hpp). A robot-side layer over the core runtime: its own static
# library, so that only programs that read data files link zlib. nlohmann-json is header-only and
# stays private.
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(ces_datasets STATIC labelled_csv.cpp predictions.cpp)
add_library(ces::datasets ALIAS ces_datasets)
set_target_properties(ces_datasets PROPERTIES OUTPUT_NAME ces_datasets EXPORT_NAME datasets
                                              POSITION_INDEPENDENT_CODE ON)
target_link_libraries(ces_datasets PUBLIC ces::runtime PRIVATE ZLIB::ZLIB
                      $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_options(ces_datasets PRIVATE -Wall -Wextra)

install(TARGETS ces_datasets EXPORT CESTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
