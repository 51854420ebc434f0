# CESCompiler.cmake — build CES programs with cesc.
#
#   add_ces_executable(NAME SOURCE.ces [more sources ...] [CESC_OPTIONS option ...])
#
# Each .ces source is translated by cesc into ${CMAKE_CURRENT_BINARY_DIR}/NAME.ces-gen/STEM.cpp
# (rebuilt when the .ces file or cesc changes); other sources are compiled as they are. The
# executable links ces::runtime. The translation sees the target's include directories and
# compile definitions (so the analysis parse and the real compile agree), and the .ces file's
# directory is on the include path (for its "quoted" includes).
#
# In this project's build tree cesc is the target `cesc`; from an installed package
# (find_package(CES)) it is the imported executable ces::cesc.
include_guard(GLOBAL)

function(add_ces_executable name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "" "CESC_OPTIONS")
  if(TARGET cesc)
    set(_cesc cesc)
  elseif(TARGET ces::cesc)
    set(_cesc ces::cesc)
  else()
    message(FATAL_ERROR "add_ces_executable(${name}): cesc is not available (build CES with the compiler)")
  endif()
  if(NOT ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "add_ces_executable(${name}): no sources")
  endif()

  set(_inc "$<TARGET_PROPERTY:${name},INCLUDE_DIRECTORIES>")
  set(_def "$<TARGET_PROPERTY:${name},COMPILE_DEFINITIONS>")
  set(_rt_inc "$<TARGET_PROPERTY:ces::runtime,INTERFACE_INCLUDE_DIRECTORIES>")

  set(_sources)
  set(_dirs)
  foreach(_src IN LISTS ARG_UNPARSED_ARGUMENTS)
    get_filename_component(_abs "${_src}" ABSOLUTE)
    if(_abs MATCHES "\\.ces$")
      get_filename_component(_stem "${_abs}" NAME)
      string(REGEX REPLACE "\\.ces$" "" _stem "${_stem}")
      get_filename_component(_dir "${_abs}" DIRECTORY)
      set(_out "${CMAKE_CURRENT_BINARY_DIR}/${name}.ces-gen/${_stem}.cpp")
      add_custom_command(
        OUTPUT "${_out}"
        COMMAND ${_cesc} "${_abs}" -o "${_out}" ${ARG_CESC_OPTIONS} --
                "$<$<BOOL:${_rt_inc}>:-I$<JOIN:${_rt_inc},;-I>>"
                "$<$<BOOL:${_inc}>:-I$<JOIN:${_inc},;-I>>"
                "$<$<BOOL:${_def}>:-D$<JOIN:${_def},;-D>>"
        DEPENDS "${_abs}" ${_cesc}
        COMMENT "cesc ${_src}"
        COMMAND_EXPAND_LISTS VERBATIM)
      list(APPEND _sources "${_out}")
      list(APPEND _dirs "${_dir}")
    else()
      list(APPEND _sources "${_src}")
    endif()
  endforeach()
  add_executable(${name} ${_sources})
  target_link_libraries(${name} PRIVATE ces::runtime)
  if(_dirs)
    list(REMOVE_DUPLICATES _dirs)
    target_include_directories(${name} PRIVATE ${_dirs})
  endif()
endfunction()
