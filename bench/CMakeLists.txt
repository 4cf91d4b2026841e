# Benchmarks (Google Benchmark, Release build); not part of the test suite.

# Renderer (src/render): ./build/bench/bench_render --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE breaksim_render benchmark::benchmark)
