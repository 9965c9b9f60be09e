objmem_test(perceptual_memory_test perceptual_memory_test.cc objmem_memory
  absl::strings)
objmem_test(quantized_l1_index_test quantized_l1_index_test.cc objmem_memory
  absl::strings)
objmem_test(candidate_search_test candidate_search_test.cc objmem_memory
  absl::strings)
objmem_test(worker_pool_test worker_pool_test.cc objmem_memory)
# The same checks on the scan's lower instruction sets (AVX2 is picked when
# the CPU has it).
foreach(level sse2 portable)
  foreach(test quantized_l1_index_test candidate_search_test)
    add_test(NAME ${test}_${level} COMMAND ${test})
    set_tests_properties(${test}_${level} PROPERTIES ENVIRONMENT
      OBJMEM_SIMD=${level})
  endforeach()
endforeach()
