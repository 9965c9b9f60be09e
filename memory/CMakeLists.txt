# The perceptual memory (the paper's instance-based learning) and its exact
# nearest-neighbour search, with the concurrency it needs.
# Two parts a client uses without the memory itself (and without the
# science it links): a search's limits and parameters, and the worker pool.
add_library(objmem_search_parameters search_parameters.cc)
objmem_room(objmem_search_parameters memory)
target_link_libraries(objmem_search_parameters PUBLIC absl::status
  PRIVATE absl::strings)
add_library(objmem_worker_pool worker_pool.cc)
objmem_room(objmem_worker_pool memory)
target_link_libraries(objmem_worker_pool PUBLIC Threads::Threads)

add_library(objmem_memory
  answer_doubt.cc
  ball_index.cc
  instance.cc
  memory_search.cc
  perceptual_memory.cc
  quantized_l1_index.cc
)
objmem_room(objmem_memory memory)
# The codes' loops vectorize only when a float comparison and conversion may
# be computed for every lane (no trap is ever enabled); the arithmetic and
# its rounding are unchanged.
set_source_files_properties(quantized_l1_index.cc PROPERTIES COMPILE_OPTIONS
  "-fno-trapping-math")
target_link_libraries(objmem_memory
  PUBLIC objmem_recognition objmem_search_parameters objmem_worker_pool
    absl::btree absl::flat_hash_map absl::status
    absl::statusor
    Threads::Threads
  PRIVATE absl::strings)
