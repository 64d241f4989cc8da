# Benchmarks (Google Benchmark, libbenchmark-dev); commands and results in docs/benchmarks.md.
if(benchmark_FOUND)
  foreach(bench bench_pipeline bench_scanner)
    add_executable(${bench} ${bench}.cpp)
    target_link_libraries(${bench} laam_core benchmark::benchmark)
  endforeach()
endif()
