# The science of the paper: GOOD, colour constancy, the 14 distances, ESF and
# VFH, and the options that make a system configuration. Depends on PCL and
# Eigen only (both private); PCL's heavy headers stay in
# pcl_baseline_descriptors.cc.
# What this build is (build_info.h), apart: the robot's CLI says it without
# linking the science.
add_library(objmem_build_info build_info.cc)
objmem_room(objmem_build_info recognition)
target_link_libraries(objmem_build_info PRIVATE absl::strings)

add_library(objmem_recognition
  cloud_validation.cc
  color_descriptor.cc
  distance_function.cc
  good_descriptor.cc
  object_view.cc
  pcl_baseline_descriptors.cc
  recognition_options.cc
  shape_descriptor.cc
  weighted_distance.cc
)
objmem_room(objmem_recognition recognition)
# Reductions vectorize only when the compiler may reassociate them.
set_source_files_properties(distance_function.cc PROPERTIES COMPILE_OPTIONS
  "-fno-math-errno;-fno-trapping-math;-fassociative-math;-fno-signed-zeros")
# The colour histogram's loops vectorize only when a float division or
# conversion may be computed for every lane (no trap is ever enabled); the
# arithmetic and its rounding are unchanged.
set_source_files_properties(color_descriptor.cc PROPERTIES COMPILE_OPTIONS
  "-fno-trapping-math")
target_include_directories(objmem_recognition SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# The build's description (build_info.h): the commit, regenerated at every
# build but rewritten only when it changes.
set(build_commit_header ${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.h)
add_custom_target(objmem_build_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DOUTPUT=${build_commit_header} -P ${PROJECT_SOURCE_DIR}/cmake/build_commit.cmake
  BYPRODUCTS ${build_commit_header}
  COMMENT "objmem's commit")
add_dependencies(objmem_build_info objmem_build_commit)
target_include_directories(objmem_build_info PRIVATE
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
set_source_files_properties(build_info.cc PROPERTIES COMPILE_DEFINITIONS
  "OBJMEM_VERSION=\"${PROJECT_VERSION}\";OBJMEM_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
target_link_libraries(objmem_recognition
  PUBLIC objmem_cloud objmem_build_info absl::status absl::statusor
  PRIVATE Eigen3::Eigen absl::strings ${PCL_LIBRARIES})
