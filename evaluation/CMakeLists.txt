# The paper's evaluations: the simulated teacher (open-ended), k-fold
# cross-validation (offline), recognition under changed light, the review
# queue's simulated reviewers, the agents
# they drive (an in-process memory or a server through the client
# library), dataset loading, the descriptor cache and the views described
# once for a sweep (view_descriptions), and the scene evaluation over
# synthetic table-top frames (synthetic_scene, scene_evaluation).
add_library(objmem_evaluation
  cross_validation.cc
  descriptor_cache.cc
  evaluation_dataset.cc
  fold_memories.cc
  lighting.cc
  memory_server_agent.cc
  perceptual_memory_agent.cc
  review_evaluation.cc
  scene_evaluation.cc
  simulated_teacher.cc
  synthetic_scene.cc
  tracking_evaluation.cc
  tracking_metrics.cc
  view_descriptions.cc
)
objmem_room(objmem_evaluation evaluation)
target_link_libraries(objmem_evaluation
  PUBLIC objmem_memory objmem_scene objmem_tracking objmem_client absl::status
    absl::statusor
  PRIVATE objmem_cloud_io absl::strings)
