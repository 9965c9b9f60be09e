# The tracking room: a camera's frames kept as tracks with stable ids
# (association, lost-track memory, re-identification), each recognized from
# all its views (fusion). Depends on the memory and scene rooms for their
# types; no gRPC, storage or sessions (the server keeps those).
# The options alone (tracker_options.h: a table of plain fields), which the
# robot's CLI maps to the wire without linking the science.
add_library(objmem_tracker_options tracker_options.cc)
objmem_room(objmem_tracker_options tracking)
# Its limits are the scene's and the search's own (kMaxSceneObjects,
# kMaxNeighbours), from their small targets.
target_link_libraries(objmem_tracker_options PUBLIC absl::status
  PRIVATE objmem_scene_options objmem_search_parameters absl::strings)

add_library(objmem_tracking
  camera_pose.cc
  label_fusion.cc
  linear_assignment.cc
  tracker.cc
)
objmem_room(objmem_tracking tracking)
target_link_libraries(objmem_tracking
  PUBLIC objmem_memory objmem_scene objmem_tracker_options absl::status
    absl::statusor
  PRIVATE absl::strings)
