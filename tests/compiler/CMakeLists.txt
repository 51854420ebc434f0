# Unit tests of cesc's lexer pass and emitter (no CompilerInstance, no Clang parse).
if(NOT TARGET cesc_lib)
  return()
endif()
add_executable(cesc_lexer_tests test_lexpass.cpp)
target_link_libraries(cesc_lexer_tests PRIVATE cesc_lex ces_catch_main)
catch_discover_tests(cesc_lexer_tests TEST_PREFIX "cesc lexer: " EXTRA_ARGS -w NoTests)

# cesc on mutated and truncated .ces files: exit 0 or 1 with a located error, never a signal, a
# hang or a partial/stale output file (docs/reliability.md).
if(TARGET cesc)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME "cesc: mutated and truncated programs"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cesc_mutations.py
                   $<TARGET_FILE:cesc> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/mutations)
  # COST: started first (see tests/programs/CMakeLists.txt).
  set_tests_properties("cesc: mutated and truncated programs" PROPERTIES TIMEOUT 900 COST 110)
endif()
