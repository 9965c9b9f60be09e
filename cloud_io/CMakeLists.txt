# Point cloud files (.pcd, .ply) and ROS PointCloud2 layouts read into the
# plain cloud. Headers are checked by objmem before PCL's readers see a
# file; PCL's headers stay in cloud_io.cc and binary_pcd_reader.cc.
add_library(objmem_cloud_io
  binary_pcd_reader.cc
  cloud_io.cc
  pcd_header.cc
  ply_header.cc
  point_cloud2.cc
)
objmem_room(objmem_cloud_io cloud_io)
target_include_directories(objmem_cloud_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(objmem_cloud_io
  PUBLIC objmem_cloud absl::status absl::statusor
  PRIVATE Eigen3::Eigen absl::strings ${PCL_LIBRARIES})
