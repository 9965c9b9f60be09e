# The recognition core: the science of the paper. Depends on PCL and Eigen
# only; compiles and is tested without gRPC or SQLite. PCL's heavy headers are
# confined to cloud_io.cc and pcl_descriptors.cc.
add_library(objmem_recognition
  candidate_search.cc
  cloud_io.cc
  cloud_validation.cc
  color_constancy.cc
  cross_validation.cc
  distance_function.cc
  good_descriptor.cc
  object_view.cc
  pcl_baseline_descriptors.cc
  perceptual_memory.cc
  perceptual_memory_agent.cc
  quantized_l1_index.cc
  recognition_batcher.cc
  recognition_options.cc
  shape_descriptor.cc
  simulated_teacher.cc
  weighted_distance.cc
  worker_pool.cc
)
# Reductions vectorize only when the compiler may reassociate them.
set_source_files_properties(distance_function.cc PROPERTIES COMPILE_OPTIONS
  "-fno-math-errno;-fno-trapping-math;-fassociative-math;-fno-signed-zeros")
target_include_directories(objmem_recognition PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(objmem_recognition SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(objmem_recognition PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(objmem_recognition
  PUBLIC absl::status absl::statusor Threads::Threads
  PRIVATE Eigen3::Eigen absl::strings ${PCL_LIBRARIES})
