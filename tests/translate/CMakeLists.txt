# cesc's golden-file translation tests: NAME.ces with NAME.expect (the generated C++) and/or
# NAME.cerr (cesc's standard error). One CTest test per case; every NAME.expect is also compiled
# against ces::runtime, and run when NAME.stdout gives its expected output.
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
    target_include_directories(translate_${_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(translate_${_name} PRIVATE ces::runtime)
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
