# Point cloud files (.pcd, .ply) and ROS PointCloud2 layouts read into the
# plain cloud, by objmem's own readers: no PCL, so that the robot's CLI and
# the HTTP gateway read files without it.
add_library(objmem_cloud_io
  cloud_io.cc
  lzf.cc
  pcd_file.cc
  ply_file.cc
  point_cloud2.cc
)
objmem_room(objmem_cloud_io cloud_io)
target_link_libraries(objmem_cloud_io
  PUBLIC objmem_cloud absl::status absl::statusor
  PRIVATE absl::strings)
