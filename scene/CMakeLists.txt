# The scene room: a whole frame in, its table and the objects on it out
# (the paper's Object Detection), with PCL's segmentation modules; and each
# object's geometry (pose and boxes) from GOOD's reference frame. Depends on
# the cloud and recognition rooms and, privately, PCL.
add_library(objmem_scene
  scene_detection.cc
  scene_object.cc
  scene_options.cc
  table_top_segmentation.cc
)
objmem_room(objmem_scene scene)
target_include_directories(objmem_scene SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(objmem_scene
  PUBLIC objmem_cloud objmem_recognition absl::status absl::statusor
  PRIVATE Eigen3::Eigen absl::strings ${PCL_LIBRARIES})
