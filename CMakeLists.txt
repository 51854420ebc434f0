cmake_minimum_required(VERSION 3.25)
project(CES VERSION 0.1.0 DESCRIPTION "C++ for embedded systems: probabilistic values and learning in C++"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(CES_BUILD_COMPILER "Build cesc (needs Clang 14 libtooling)" ON)
option(CES_BUILD_TESTS "Build the test suite" ON)
option(CES_BUILD_EXAMPLES "Build the examples" ON)
option(CES_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ON)
option(CES_BUILD_ROS "Build the ROS backend and ces_sim_node when the ROS 1 packages are there (docs/ros.md)" ON)
option(CES_BUILD_FUZZERS "Build cesc's libFuzzer targets (Clang only; docs/reliability.md)" OFF)
option(CES_WARNINGS_AS_ERRORS "Make warnings errors (-Werror) in the runtime's and cesc's own targets" OFF)
option(CES_BUILD_PEERS "Build the peers that run other libraries on CES's inputs (peers/; each when its library is found)" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
set(CES_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/CES")

find_package(fmt 9 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(CES_BUILD_FUZZERS)
  enable_testing()  # before compiler/, whose fuzz/ registers the bounded fuzz runs
endif()
add_subdirectory(runtime)
if(CES_BUILD_ROS)
  add_subdirectory(ros)
endif()
if(CES_BUILD_COMPILER AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/compiler/CMakeLists.txt")
  add_subdirectory(compiler)
endif()
# CES_WARNINGS_AS_ERRORS: -Werror on every target built from runtime/ and compiler/ (their
# subfolders included). Third-party headers are system includes, so their warnings never show.
if(CES_WARNINGS_AS_ERRORS)
  function(ces_warnings_as_errors dir)
    get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
    foreach(t IN LISTS targets)
      get_target_property(type ${t} TYPE)
      if(type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY)$")
        target_compile_options(${t} PRIVATE -Werror)
      endif()
    endforeach()
    get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
    foreach(sub IN LISTS subdirs)
      ces_warnings_as_errors("${sub}")
    endforeach()
  endfunction()
  ces_warnings_as_errors("${CMAKE_CURRENT_SOURCE_DIR}/runtime")
  if(TARGET cesc)
    ces_warnings_as_errors("${CMAKE_CURRENT_SOURCE_DIR}/compiler")
  endif()
endif()
if(CES_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
# ces-sweep (docs/sweeps.md): grids of the examples' programs, locally or on Slurm; a script, so
# installed whatever is built. The command finds its package, ces_sweep, at ../share/ces/python
# from its own folder (the default bin/ and share/ layout).
install(PROGRAMS scripts/ces-sweep DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scripts/ces_sweep DESTINATION ${CMAKE_INSTALL_DATADIR}/ces/python
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
# ces-view (viewer/, docs/debugging.md): a trace as a static web page; built when node is found.
option(CES_BUILD_VIEWER "Build ces-view, the trace viewer (needs node and npm)" ON)
if(CES_BUILD_VIEWER)
  add_subdirectory(viewer)
endif()
# Before the tests, which run the peers beside CES.
if(CES_BUILD_PEERS)
  add_subdirectory(peers)
endif()
if(CES_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CES_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- CMake package: find_package(CES) gives ces::runtime (and ces::cesc + add_ces_executable);
# find_package(CES COMPONENTS ros) also ces::ros when the ROS backend was built ----
include(CMakePackageConfigHelpers)
install(EXPORT CESTargets NAMESPACE ces:: DESTINATION "${CES_INSTALL_CMAKEDIR}")
configure_package_config_file(cmake/CESConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/CESConfig.cmake"
                              INSTALL_DESTINATION "${CES_INSTALL_CMAKEDIR}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/CESConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/CESConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/CESConfigVersion.cmake"
        DESTINATION "${CES_INSTALL_CMAKEDIR}")
