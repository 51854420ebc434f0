// Catch2's main(), compiled once for every Catch2 test executable (tests/CMakeLists.txt).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
