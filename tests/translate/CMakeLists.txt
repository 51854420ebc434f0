# cesc's golden-file translation tests: NAME.ces with NAME.expect (the generated C++) and/or
# NAME.cerr (cesc's standard error). One CTest test per case; every NAME.expect is also compiled
# against ces::runtime (with NAME.host.cpp when there is one: the main() of a case translated
# with --entry), and run when NAME.stdout gives its expected output.
#   cmake --build build --target update-translate-tests   regenerates NAME.expect / NAME.cerr.
file(GLOB _cases RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.ces")
list(SORT _cases)
set(_scratch "${CMAKE_CURRENT_BINARY_DIR}/out")
set(_update_commands)
foreach(_case IN LISTS _cases)
  string(REGEX REPLACE "\\.ces$" "" _name "${_case}")
  add_test(NAME "translate: ${_name}"
           COMMAND ${CMAKE_COMMAND} -DCESC=$<TARGET_FILE:cesc> -DNAME=${_name}
                   -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT_DIR=${_scratch} -DMODE=check
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_case.cmake)
  list(APPEND _update_commands
       COMMAND ${CMAKE_COMMAND} -DCESC=$<TARGET_FILE:cesc> -DNAME=${_name}
               -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT_DIR=${_scratch} -DMODE=update
               -P ${CMAKE_CURRENT_SOURCE_DIR}/run_case.cmake)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_name}.expect")
    # The golden C++ must compile (and link) against the runtime.
    configure_file(${_name}.expect ${CMAKE_CURRENT_BINARY_DIR}/golden/${_name}.cpp COPYONLY)
    add_executable(translate_${_name} ${CMAKE_CURRENT_BINARY_DIR}/golden/${_name}.cpp)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_name}.host.cpp")
      target_sources(translate_${_name} PRIVATE ${_name}.host.cpp)
    endif()
    target_include_directories(translate_${_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(translate_${_name} PRIVATE ces::runtime)
    # A golden is compiled to show that it compiles and to run its few lines: unoptimised and
    # without debug information it builds in a third of the time.
    target_compile_options(translate_${_name} PRIVATE -O0 -g0)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_name}.stdout")
      add_test(NAME "translate: ${_name} runs"
               COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:translate_${_name}>
                       -DWANT=${CMAKE_CURRENT_SOURCE_DIR}/${_name}.stdout
                       -P ${CMAKE_CURRENT_SOURCE_DIR}/run_program.cmake)
    endif()
  endif()
endforeach()
add_custom_target(update-translate-tests ${_update_commands}
                  DEPENDS cesc
                  COMMENT "Regenerating tests/translate/*.expect and *.cerr from cesc"
                  VERBATIM)

# The CES examples (examples/ces) are run here, where testing is enabled.
if(TARGET ces_problock)
  include(${PROJECT_SOURCE_DIR}/examples/ces/tests.cmake)
endif()

# A separate project builds a CES program with the installed package (cesc, add_ces_executable).
if(TARGET ces_runtime)
  add_test(NAME "package: CES program with the installed cesc"
           COMMAND ${CMAKE_CTEST_COMMAND}
                   --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer
                   --build-generator ${CMAKE_GENERATOR}
                   --build-options -DCMAKE_PREFIX_PATH=${PROJECT_BINARY_DIR}/tests/installed
                                   -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
                   --test-command ${CMAKE_CTEST_COMMAND} --output-on-failure)
  set_tests_properties("package: CES program with the installed cesc" PROPERTIES FIXTURES_REQUIRED ces_installed)
endif()

add_test(NAME "translate: driver errors, -o -, arguments after --"
         COMMAND ${CMAKE_COMMAND} -DCESC=$<TARGET_FILE:cesc> -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR}
                 -DOUT_DIR=${_scratch}/driver -P ${CMAKE_CURRENT_SOURCE_DIR}/driver_checks.cmake)
