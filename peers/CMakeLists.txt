# Peers: other libraries' implementations of what a CES example does, built to compare with it
# on the same inputs (docs/localization.md). Each is built only when its library is installed.

# MRPT 2.5's particle filter on the laser logs of ces-mcl (Debian: libmrpt-dev).
find_package(mrpt-slam 2.5 QUIET CONFIG)
if(NOT mrpt-slam_FOUND)
  message(STATUS "MRPT (mrpt-slam) not found: the MRPT localization peer ces_mrpt_mcl is not built "
                 "(apt-get install libmrpt-dev)")
elseif(NOT TARGET ces::localization)
  message(STATUS "ces::localization is not built: the MRPT localization peer ces_mrpt_mcl is not built")
else()
  add_subdirectory(mrpt)
endif()
