# Learning (spec §5): function approximators' evaluation and scores, input standardisation
# (standardisation.hpp), the shipped kinds, the Adam step, weight files and the --weights
# session. Included from runtime/CMakeLists.txt; Eigen and nlohmann-json stay private (they are
# header-only and must not appear in the installed package's link interface).
find_package(nlohmann_json 3 REQUIRED)

target_sources(ces_runtime PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/evaluation.cpp      # fa<In, Out>: construction, shapes, a plain input
  ${CMAKE_CURRENT_LIST_DIR}/evaluation_per_draw.cpp # fa<In, Out> of a prob<> input, per draw
  ${CMAKE_CURRENT_LIST_DIR}/train_continuous.cpp # train() of a continuous value
  ${CMAKE_CURRENT_LIST_DIR}/scores.cpp          # score propagation, gradients, train() bookkeeping
  ${CMAKE_CURRENT_LIST_DIR}/shipped_kinds.cpp   # the linear and twoLayerNeuronet approximators
  ${CMAKE_CURRENT_LIST_DIR}/adam_step.cpp       # the training step: Adam's update
  ${CMAKE_CURRENT_LIST_DIR}/training_losses.cpp # the losses per net a trace reports
  ${CMAKE_CURRENT_LIST_DIR}/weight_files.cpp    # weight files: save and load, the weight store
  ${CMAKE_CURRENT_LIST_DIR}/weight_file_parse.cpp # weight files: the strict read and checksum check
  ${CMAKE_CURRENT_LIST_DIR}/weights_session.cpp # --weights: load at construction, save at exit
)
target_link_libraries(ces_runtime PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# Adam's update loop is vectorised with `#pragma omp simd` (-fopenmp-simd: the pragma only, no
# OpenMP runtime); without errno (nothing in the file reads it) sqrt is one instruction instead of
# a call guarded by a branch, which is what lets the loop vectorise. Neither changes a result.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/adam_step.cpp PROPERTIES
                            COMPILE_OPTIONS "-fopenmp-simd;-fno-math-errno")
