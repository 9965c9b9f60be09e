find_package(benchmark REQUIRED)

# Built by default, never part of the test run (no add_test).
add_executable(recognition_benchmark recognition_benchmark.cc)
target_link_libraries(recognition_benchmark PRIVATE objmem_test_support
  benchmark::benchmark absl::strings)
