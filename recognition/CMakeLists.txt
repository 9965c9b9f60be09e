# The recognition core: the science of the paper. Depends on PCL and Eigen
# only; compiles and is tested without gRPC or SQLite. PCL's heavy headers are
# confined to cloud_io.cc and pcl_descriptors.cc.
add_library(objmem_recognition
  cloud_io.cc
  cloud_validation.cc
  good_descriptor.cc
)
target_include_directories(objmem_recognition PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(objmem_recognition SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(objmem_recognition PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(objmem_recognition
  PUBLIC absl::status absl::statusor
  PRIVATE Eigen3::Eigen absl::strings ${PCL_LIBRARIES})
