# The scene room: a whole frame in, its table and the objects on it out
# (the paper's Object Detection), with PCL's segmentation modules; and each
# object's geometry (pose and boxes) from GOOD's reference frame. Depends on
# the cloud and recognition rooms and, privately, PCL.
# The options alone (scene_options.h: a table of plain fields), which the
# robot's CLI maps to the wire without linking PCL.
add_library(objmem_scene_options scene_options.cc)
objmem_room(objmem_scene_options scene)
target_link_libraries(objmem_scene_options PUBLIC absl::status
  PRIVATE absl::strings)

add_library(objmem_scene
  scene_detection.cc
  scene_object.cc
  table_top_segmentation.cc
)
objmem_room(objmem_scene scene)
target_include_directories(objmem_scene SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(objmem_scene
  PUBLIC objmem_cloud objmem_recognition objmem_scene_options absl::status
    absl::statusor
  PRIVATE Eigen3::Eigen absl::strings ${PCL_LIBRARIES})
