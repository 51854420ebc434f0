# Orocos BFL, the Bayesian Filtering Library (Debian: liborocos-bfl-dev), as OrocosBFL::bfl.
# Its pkg-config file ends its Cflags with a bare "-I" (which would swallow the next compiler
# argument), so the header directory and the library are found directly, with pkg-config's
# paths only as hints.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(PC_OROCOS_BFL QUIET orocos-bfl)
endif()
find_path(OrocosBFL_INCLUDE_DIR filter/bootstrapfilter.h
          HINTS ${PC_OROCOS_BFL_INCLUDEDIR} PATH_SUFFIXES bfl)
find_library(OrocosBFL_LIBRARY orocos-bfl HINTS ${PC_OROCOS_BFL_LIBDIR})
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OrocosBFL REQUIRED_VARS OrocosBFL_LIBRARY OrocosBFL_INCLUDE_DIR
                                  VERSION_VAR PC_OROCOS_BFL_VERSION)
if(OrocosBFL_FOUND AND NOT TARGET OrocosBFL::bfl)
  add_library(OrocosBFL::bfl UNKNOWN IMPORTED)
  # BFL's headers are old C++ (deprecated Boost headers, unused parameters): system headers.
  set_target_properties(OrocosBFL::bfl PROPERTIES IMPORTED_LOCATION "${OrocosBFL_LIBRARY}"
                        INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${OrocosBFL_INCLUDE_DIR}"
                        INTERFACE_INCLUDE_DIRECTORIES "${OrocosBFL_INCLUDE_DIR}")
endif()
mark_as_advanced(OrocosBFL_INCLUDE_DIR OrocosBFL_LIBRARY)
