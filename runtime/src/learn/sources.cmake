# The numeric layer of learning (spec §5): the shipped approximator kinds, the Adam optimiser and
# weight files. Included from runtime/CMakeLists.txt; Eigen and nlohmann-json stay private (they
# are header-only and must not appear in the installed package's link interface).
find_package(nlohmann_json 3 REQUIRED)

target_sources(ces_runtime PRIVATE
  # --- learning sources (add further src/learn files here) ---
  ${CMAKE_CURRENT_LIST_DIR}/approximators.cpp
  ${CMAKE_CURRENT_LIST_DIR}/optimizer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/weights.cpp
  # --- end of learning sources ---
)
target_link_libraries(ces_runtime PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# Adam's update loop is vectorised with `#pragma omp simd` (-fopenmp-simd: the pragma only, no
# OpenMP runtime); without errno (nothing in the file reads it) sqrt is one instruction instead of
# a call guarded by a branch, which is what lets the loop vectorise. Neither changes a result.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/optimizer.cpp PROPERTIES
                            COMPILE_OPTIONS "-fopenmp-simd;-fno-math-errno")
