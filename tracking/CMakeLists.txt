# The tracking room: a camera's frames kept as tracks with stable ids
# (association, lost-track memory, re-identification), each recognized from
# all its views (fusion). Depends on the memory and scene rooms for their
# types; no gRPC, storage or sessions (the server keeps those).
add_library(objmem_tracking
  camera_pose.cc
  label_fusion.cc
  linear_assignment.cc
  tracker.cc
  tracker_options.cc
)
objmem_room(objmem_tracking tracking)
target_link_libraries(objmem_tracking
  PUBLIC objmem_memory objmem_scene absl::status absl::statusor
  PRIVATE absl::strings)
