# libFuzzer targets for cesc (CES_BUILD_FUZZERS, off by default; Clang only). docs/reliability.md
#   cmake --preset fuzz && cmake --build --preset fuzz        (the lexer pass's: what CI runs)
#   cmake --build --preset fuzz-full                          (both)
#   build-fuzz/compiler/fuzz/cesc_fuzz_lexpass    -max_total_time=60 CORPUS build-fuzz/compiler/fuzz/seeds
#   CESC_FUZZ_PCH=build-fuzz/compiler/fuzz/ces.hpp.pch CESC_FUZZ_RUNTIME_INCLUDE=build-fuzz/compiler/fuzz/runtime-include \
#     build-fuzz/compiler/fuzz/cesc_fuzz_translate ...
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CES_BUILD_FUZZERS needs Clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-14")
endif()
set(_san address,undefined)
# The library under test is instrumented for coverage and the sanitizers; the fuzzers link libFuzzer.
foreach(_lib cesc_lex cesc_lib)
  target_compile_options(${_lib} PRIVATE -fsanitize=fuzzer-no-link,${_san} -fno-omit-frame-pointer
                                         -fno-sanitize-recover=undefined)
endforeach()
# The lexer pass's fuzzer needs only cesc_lex (quick to build: CI's fuzz stage); the whole
# pipeline's needs all of cesc_lib (preset fuzz-full).
add_executable(cesc_fuzz_lexpass fuzz_lexpass.cpp)
target_link_libraries(cesc_fuzz_lexpass PRIVATE cesc_lex)
add_executable(cesc_fuzz_translate fuzz_translate.cpp)
target_link_libraries(cesc_fuzz_translate PRIVATE cesc_lib)
foreach(_f lexpass translate)
  target_compile_options(cesc_fuzz_${_f} PRIVATE -fsanitize=fuzzer,${_san} -fno-omit-frame-pointer
                                                 -fno-sanitize-recover=undefined)
  target_link_options(cesc_fuzz_${_f} PRIVATE -fsanitize=fuzzer,${_san})
endforeach()

# The seed corpus: every .ces file of the examples and the golden tests.
file(GLOB_RECURSE _seeds CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/*.ces"
     "${PROJECT_SOURCE_DIR}/tests/translate/*.ces" "${PROJECT_SOURCE_DIR}/tests/programs/*.ces")
set(CESC_FUZZ_SEEDS "${CMAKE_CURRENT_BINARY_DIR}/seeds")
file(MAKE_DIRECTORY "${CESC_FUZZ_SEEDS}")
foreach(_s IN LISTS _seeds)
  file(RELATIVE_PATH _rel "${PROJECT_SOURCE_DIR}" "${_s}")
  string(REPLACE "/" "_" _flat "${_rel}")
  configure_file("${_s}" "${CESC_FUZZ_SEEDS}/${_flat}" COPYONLY)
endforeach()

# <ces/ces.hpp> precompiled by the same Clang, for cesc_fuzz_translate (see fuzz_translate.cpp),
# from a snapshot of the runtime headers taken at build time: an edit of the source tree's headers
# during a run would make the PCH stale and every later input a fatal error.
file(GLOB_RECURSE _runtime_headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/runtime/include/*.hpp")
set(_snapshot "${CMAKE_CURRENT_BINARY_DIR}/runtime-include")
set(_pch "${CMAKE_CURRENT_BINARY_DIR}/ces.hpp.pch")
add_custom_command(OUTPUT "${_pch}"
  COMMAND ${CMAKE_COMMAND} -E rm -rf "${_snapshot}"
  COMMAND ${CMAKE_COMMAND} -E copy_directory "${PROJECT_SOURCE_DIR}/runtime/include" "${_snapshot}"
  COMMAND ${CMAKE_CXX_COMPILER} -x c++-header -std=c++20 -fno-color-diagnostics -I "${_snapshot}"
          "${_snapshot}/ces/ces.hpp" -o "${_pch}"
  DEPENDS ${_runtime_headers}
  COMMENT "Precompiling <ces/ces.hpp> (a snapshot) for cesc_fuzz_translate" VERBATIM)
add_custom_target(cesc_fuzz_pch ALL DEPENDS "${_pch}")
add_dependencies(cesc_fuzz_translate cesc_fuzz_pch)

# The bounded runs: ctest --preset fuzz (the lexer pass's, what CI does: scripts/test.sh) or
# ctest --preset fuzz-full (both). A finding fails the test and
# leaves crash-*/timeout-* files in the build directory.
set(CESC_FUZZ_SECONDS 30 CACHE STRING "seconds per bounded fuzz run (ctest --preset fuzz)")
set(CESC_FUZZ_TRANSLATE_SECONDS 30 CACHE STRING "seconds of the bounded whole-pipeline fuzz run")
set(_corpus "${CMAKE_CURRENT_BINARY_DIR}/corpus")
add_test(NAME "fuzz: cesc lexer pass"
         COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                 $<TARGET_FILE:cesc_fuzz_lexpass> -max_total_time=${CESC_FUZZ_SECONDS} -timeout=10
                 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1
                 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/lexpass- ${_corpus}/lexpass ${CESC_FUZZ_SEEDS})
add_test(NAME "fuzz: cesc whole pipeline"
         COMMAND ${CMAKE_COMMAND} -E env CESC_FUZZ_PCH=${_pch} CESC_FUZZ_RUNTIME_INCLUDE=${_snapshot}
                 ASAN_OPTIONS=detect_leaks=1
                 LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/compiler/lsan.supp
                 $<TARGET_FILE:cesc_fuzz_translate> -max_total_time=${CESC_FUZZ_TRANSLATE_SECONDS}
                 -timeout=60 -rss_limit_mb=4096 -max_len=4096 -print_final_stats=1
                 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/translate- ${_corpus}/translate ${CESC_FUZZ_SEEDS})
file(MAKE_DIRECTORY "${_corpus}/lexpass" "${_corpus}/translate")
set_tests_properties("fuzz: cesc lexer pass" "fuzz: cesc whole pipeline" PROPERTIES LABELS fuzz)
