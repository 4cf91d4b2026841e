# Benchmarks (Google Benchmark, Release build); not part of the test suite.
