# Unit tests of cesc's lexer pass and emitter (no CompilerInstance, no Clang parse).
if(NOT TARGET cesc_lib)
  return()
endif()
add_executable(cesc_lexer_tests test_lexpass.cpp)
target_link_libraries(cesc_lexer_tests PRIVATE cesc_lib Catch2::Catch2)
catch_discover_tests(cesc_lexer_tests TEST_PREFIX "cesc lexer: ")
