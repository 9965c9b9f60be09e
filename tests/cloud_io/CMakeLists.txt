objmem_test(cloud_io_test cloud_io_test.cc objmem_cloud_io objmem_recognition)
objmem_test(point_cloud2_test point_cloud2_test.cc objmem_cloud_io)
# PCL's own readers and writers, the oracle of objmem's (the test alone
# links PCL's I/O).
objmem_test(cloud_file_conformance_test cloud_file_conformance_test.cc
  objmem_cloud_io)
target_include_directories(cloud_file_conformance_test SYSTEM PRIVATE
  ${PCL_INCLUDE_DIRS})
target_link_libraries(cloud_file_conformance_test PRIVATE ${PCL_io_LIBRARY}
  ${PCL_common_LIBRARY} Eigen3::Eigen)
