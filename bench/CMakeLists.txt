# Benchmarks (Google Benchmark, Release build); not part of the test suite.
add_executable(bench_fragmenter bench_fragmenter.cpp)
target_link_libraries(bench_fragmenter PRIVATE breaksim_fragmenter breaksim_scene benchmark::benchmark)
target_compile_definitions(bench_fragmenter PRIVATE BREAKSIM_ASSETS_DIR="${BREAKSIM_ASSETS_DIR}")
