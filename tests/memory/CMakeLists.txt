objmem_test(perceptual_memory_test perceptual_memory_test.cc objmem_memory
  absl::strings)
objmem_test(quantized_l1_index_test quantized_l1_index_test.cc objmem_memory
  absl::strings)
# Its reruns on the lower SIMD levels (below), and its two exactness checks
# over large memories (every metric's ball search against a full scan,
# batches against single searches: checks of values at scale, whose code
# runs under the sanitizers in ball_index_test, quantized_l1_index_test and
# this binary's other tests), run in the shipped build's pass only.
objmem_test(memory_search_test memory_search_test.cc SHIPPED_CHECKS
  objmem_memory absl::strings)
if(NOT OBJMEM_BUILD_UNIT_SUITES)
  add_test(NAME memory_search_test_exactness COMMAND memory_search_test
    --gtest_filter=MemorySearchTest.BallsAnswerAsAFullScanForEveryMetric:MemorySearchTest.BatchesAreExact)
  set_tests_properties(memory_search_test_exactness PROPERTIES
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
objmem_test(ball_index_test ball_index_test.cc objmem_memory)
objmem_test(row_blocks_test row_blocks_test.cc objmem_memory)
objmem_test(worker_pool_test worker_pool_test.cc objmem_memory)
# The same checks on the scan's lower instruction sets (AVX2 is picked when
# the CPU has it): every kernel sum, and one search through each kernel (the
# searches' other cases differ in no kernel call).
foreach(level sse2 portable)
  add_test(NAME memory_search_test_${level} COMMAND memory_search_test
    --gtest_filter=MemorySearchTest.BatchesAreExact:MemorySearchTest.SearchesWithThePinnedKernel)
  set_tests_properties(memory_search_test_${level} PROPERTIES
    ENVIRONMENT OBJMEM_SIMD=${level})
  if(OBJMEM_BUILD_UNIT_SUITES)
    add_test(NAME quantized_l1_index_test_${level}
      COMMAND quantized_l1_index_test)
    set_tests_properties(quantized_l1_index_test_${level} PROPERTIES
      ENVIRONMENT OBJMEM_SIMD=${level})
  endif()
endforeach()
