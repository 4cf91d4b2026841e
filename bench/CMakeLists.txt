# Benchmarks (Google Benchmark, Release build); not part of the test suite.
add_executable(bench_fragmenter bench_fragmenter.cpp)
target_link_libraries(bench_fragmenter PRIVATE breaksim_fragmenter breaksim_scene benchmark::benchmark)
target_compile_definitions(bench_fragmenter PRIVATE BREAKSIM_ASSETS_DIR="${BREAKSIM_ASSETS_DIR}")

# Renderer (src/render): ./build/bench/bench_render --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE breaksim_render benchmark::benchmark)

# MPI messages (src/parallel/codec): ./build/bench/bench_codec --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
add_executable(bench_codec bench_codec.cpp)
target_link_libraries(bench_codec PRIVATE breaksim_parallel breaksim_scene benchmark::benchmark)
