# A separate project that uses the INSTALLED CES package, as a user's project would.
cmake_minimum_required(VERSION 3.25)
project(ces_consumer LANGUAGES CXX)
find_package(CES REQUIRED)

add_executable(spec_program spec_program.cpp)
target_link_libraries(spec_program PRIVATE ces::runtime)

enable_testing()
add_test(NAME spec_program COMMAND spec_program)
