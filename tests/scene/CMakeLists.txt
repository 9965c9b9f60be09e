objmem_test(table_top_segmentation_test table_top_segmentation_test.cc
  objmem_scene objmem_cloud_io objmem_evaluation)
# PCL's own console, read by the test that checks it is quiet from the start.
target_include_directories(table_top_segmentation_test SYSTEM PRIVATE
  ${PCL_INCLUDE_DIRS})
target_link_libraries(table_top_segmentation_test PRIVATE pcl_common)
