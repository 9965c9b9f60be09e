# The perceptual memory (the paper's instance-based learning) and its exact
# nearest-neighbour search, with the concurrency it needs.
add_library(objmem_memory
  ball_index.cc
  instance.cc
  memory_search.cc
  perceptual_memory.cc
  quantized_l1_index.cc
  search_parameters.cc
  worker_pool.cc
)
objmem_room(objmem_memory memory)
target_link_libraries(objmem_memory
  PUBLIC objmem_recognition absl::btree absl::flat_hash_map absl::status
    absl::statusor
    Threads::Threads
  PRIVATE absl::strings)
