# ces_bench: every benchmark pair <case>_ces / <case>_baseline in one binary and one run, so the
# ratios compare like with like. Run: build/bench/ces_bench  (see docs/performance.md).
find_package(benchmark REQUIRED)
add_executable(ces_bench ces_bench.cpp)
target_link_libraries(ces_bench PRIVATE ces::runtime benchmark::benchmark)
target_compile_options(ces_bench PRIVATE -O3)

# The mail robot's probes, built on request only (experiments/README.md).
add_subdirectory(experiments)
