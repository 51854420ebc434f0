# ces_bench: every benchmark pair <case>_ces / <case>_baseline (or _peer) in one binary and one
# run, so the ratios compare like with like. Run: build/bench/ces_bench  (see docs/performance.md).
# The mail robot's loop (mail_loop.cpp) runs examples/mail.ces itself: cesc translates it with
# --entry ces_mail_program, so the program's main is a function the benchmark calls.
find_package(benchmark REQUIRED)
if(TARGET cesc)
  add_ces_executable(ces_bench ces_bench.cpp mail_loop.cpp ${PROJECT_SOURCE_DIR}/examples/mail.ces
                     CESC_OPTIONS --entry ces_mail_program)
else()
  add_executable(ces_bench ces_bench.cpp)
  target_link_libraries(ces_bench PRIVATE ces::runtime)
endif()
target_link_libraries(ces_bench PRIVATE benchmark::benchmark)
target_compile_options(ces_bench PRIVATE -O3)

# The particle-filter peer (pf_peer.cpp: CES beside Orocos BFL), when BFL is installed.
find_package(OrocosBFL)
if(OrocosBFL_FOUND)
  target_sources(ces_bench PRIVATE pf_peer.cpp)
  target_link_libraries(ces_bench PRIVATE OrocosBFL::bfl)
else()
  message(STATUS "Orocos BFL not found (liborocos-bfl-dev): ces_bench without the pf*_peer pairs")
endif()

# The mail robot's probes, built on request only (experiments/README.md).
add_subdirectory(experiments)

# The Gaussian form beside samples and a hand-written Kalman filter (gaussian_bench.cpp): small, so
# it builds without cesc.
add_executable(ces_bench_gaussian gaussian_bench.cpp)
target_link_libraries(ces_bench_gaussian PRIVATE ces::runtime benchmark::benchmark Eigen3::Eigen)
target_compile_options(ces_bench_gaussian PRIVATE -O3 -Wall -Wextra)
