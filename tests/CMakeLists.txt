find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Runtime unit and statistical tests (Catch2, one CTest test per test case).
add_executable(ces_runtime_tests
  runtime/main.cpp
)
target_link_libraries(ces_runtime_tests PRIVATE ces::runtime Catch2::Catch2)
target_compile_options(ces_runtime_tests PRIVATE -Wall -Wextra)
catch_discover_tests(ces_runtime_tests TEST_PREFIX "runtime: ")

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
                 --test-command ${CMAKE_CTEST_COMMAND} --output-on-failure)
set_tests_properties("package: consumer builds and runs" PROPERTIES FIXTURES_REQUIRED ces_installed)

# cesc's golden-file translation tests (tests/translate, owned by the compiler).
if(TARGET cesc AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/translate/CMakeLists.txt")
  add_subdirectory(translate)
endif()
