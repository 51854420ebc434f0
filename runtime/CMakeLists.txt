# ces::runtime — the CES runtime library. Public headers in include/ces (no Eigen in them);
# Eigen and the heavy numerics are compiled into the library.
# The runtime's layers, one folder each, bottom to top (docs/runtime.md, "Layers"; a file includes
# only its own layer's headers or lower ones, checked by the test `runtime: includes point down`):
#   kernels/   random engines, the SIMD kernel sets, vector math, the worker pool, hashing
#   io/        atomic file writes (also built into cesc and libces_ros.so)
#   core/      prob<T>, the engine, the library draws, multiply, densities, configuration, poses
#   learn/     function approximators, training, weight files
#   robot/     the robot calls (GETSONAR...), GETTARGET's bindings, estimates; plugin loading
#   datasets/  labelled CSV files and predictions
#   sim/, localization/   robots: the corridor simulator; laser logs, maps and the laser robots
#   shell/     the program wrapper: the command line, the run's lifecycle, choosing the robot
# Atomic file writes, shared with cesc (its output file) and the ROS plugin: the one
# implementation of write-temporary-then-rename in the project (ces/atomic_file.hpp).
add_library(ces_atomic_file OBJECT src/io/atomic_file.cpp)
set_target_properties(ces_atomic_file PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_features(ces_atomic_file PUBLIC cxx_std_20)
target_include_directories(ces_atomic_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(ces_atomic_file PRIVATE -Wall -Wextra)

add_library(ces_runtime
  $<TARGET_OBJECTS:ces_atomic_file>
  src/kernels/kernels.cpp
  src/kernels/parallel.cpp
  src/kernels/vector_math.cpp
  src/core/config.cpp
  src/core/core_events.cpp
  src/core/density.cpp
  src/core/density_nd.cpp
  src/core/draws.cpp
  src/core/engine.cpp
  src/core/gaussian.cpp
  src/core/gaussian_mixture.cpp
  src/core/gaussian_nd.cpp
  src/core/gaussian_nd_rules.cpp
  src/core/library.cpp
  src/core/likelihood.cpp
  src/core/multiply.cpp
  src/core/multiply_exact.cpp
  src/core/multiply_fallback.cpp
  src/core/multiply_reweight.cpp
  src/core/multiply_weights.cpp
  src/core/pose.cpp
  src/core/prob.cpp
  src/core/sample_stats.cpp
  src/core/truncate.cpp
  src/robot/robot.cpp
  src/robot/watch.cpp
  src/robot/trace_json.cpp
  src/shell/default_robot.cpp
  src/shell/program.cpp
  src/shell/replay.cpp
  src/shell/snapshot_file.cpp
  src/shell/ros_loader.cpp
)
add_library(ces::runtime ALIAS ces_runtime)
set_target_properties(ces_runtime PROPERTIES OUTPUT_NAME ces EXPORT_NAME runtime
                                             POSITION_INDEPENDENT_CODE ON)
target_compile_features(ces_runtime PUBLIC cxx_std_20)
target_include_directories(ces_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Private headers are named by their layer: #include "kernels/random.hpp".
target_include_directories(ces_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Eigen is header-only and private: it must not appear in the installed link interface.
find_package(CLI11 2 REQUIRED CONFIG)
find_package(Threads REQUIRED) # the sample loops' worker pool (parallel.hpp)
target_link_libraries(ces_runtime PUBLIC fmt::fmt Threads::Threads ${CMAKE_DL_LIBS}
                      PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen> $<BUILD_INTERFACE:CLI11::CLI11>)
target_compile_options(ces_runtime PRIVATE -Wall -Wextra)

# The random engine and the vectorised math (docs/runtime.md, "Random draws", "Elementwise
# math"): Random123's counter-based ARS and Philox (librandom123-dev, header-only) and SLEEF's vector
# functions (libsleef-dev). Both stay private: no public header includes them. SLEEF is linked
# through the imported target ces_sleef, which the installed package config defines again for
# consumers of the static library (cmake/CESConfig.cmake.in).
find_path(CES_RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_path(CES_SLEEF_INCLUDE_DIR sleef.h REQUIRED)
find_library(CES_SLEEF_LIBRARY sleef REQUIRED)
if(NOT TARGET ces_sleef)
  add_library(ces_sleef UNKNOWN IMPORTED)
  set_target_properties(ces_sleef PROPERTIES IMPORTED_LOCATION "${CES_SLEEF_LIBRARY}"
                                             INTERFACE_INCLUDE_DIRECTORIES "${CES_SLEEF_INCLUDE_DIR}")
endif()
target_include_directories(ces_runtime PRIVATE ${CES_RANDOM123_INCLUDE_DIR})
target_link_libraries(ces_runtime PRIVATE ces_sleef)
# The kernel sets of the draws and the elementwise math (src/kernels/kernels.hpp), one file per
# instruction set, each the only file built for it and called only after the CPU check
# (src/kernels/kernels.cpp): SLEEF's scalar FMA functions, AVX2 + FMA, AVX-512F. -ffp-contract=off in all
# three: the compiler must not fuse a multiply and an add that another set rounds separately, or
# the sets would stop giving the same bits.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(ces_runtime PRIVATE src/kernels/simd_scalar.cpp src/kernels/simd_avx2.cpp src/kernels/simd_avx512.cpp
                                     src/kernels/ars_aesni.cpp)
  set_source_files_properties(src/kernels/simd_scalar.cpp PROPERTIES COMPILE_OPTIONS "-mfma;-ffp-contract=off")
  set_source_files_properties(src/kernels/simd_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
  set_source_files_properties(src/kernels/simd_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-ffp-contract=off")
  # The engine's ARS blocks: the one file built for AES-NI, called only when the CPU has it.
  set_source_files_properties(src/kernels/ars_aesni.cpp PROPERTIES COMPILE_OPTIONS "-maes;-msse4.1")
endif()

# --robot ros loads libces_ros.so at run time (ros/); the installed copy is one place it looks.
set_property(SOURCE src/shell/ros_loader.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             "CES_ROS_PLUGIN_INSTALLED=\"${CMAKE_INSTALL_FULL_LIBDIR}/libces_ros.so\"")

install(TARGETS ces_runtime EXPORT CESTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ces DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# gdb's pretty printer for ces::prob<T> (docs/debugging.md): `source` it in gdb.
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/share/ces/gdb/ces_printers.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/ces/gdb)

# The parts of the runtime in their own folders add their sources here.
include("${CMAKE_CURRENT_SOURCE_DIR}/src/sim/sources.cmake")
include("${CMAKE_CURRENT_SOURCE_DIR}/src/learn/sources.cmake")
add_subdirectory(src/localization)
add_subdirectory(src/datasets) # robot-side data: labelled CSV files, predictions (ces::datasets)
