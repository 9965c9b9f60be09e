# The ROS bridge node, objmem-bridge: roscpp over the C++ client, built where
# Debian's ROS 1 development packages are (deploy/install-deps.sh build
# installs them; without them it is skipped, and the ROS test fails where
# OBJMEM_REQUIRE_ROS=1). This build folder is a ROS package (`objmem`:
# package.xml, the node, objmem_bridge.launch with every parameter), for
# roslaunch.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ROS_BRIDGE IMPORTED_TARGET roscpp sensor_msgs
  visualization_msgs tf2_ros)
if(NOT ROS_BRIDGE_FOUND)
  message(STATUS "objmem-bridge not built: no roscpp, sensor_msgs, "
    "visualization_msgs or tf2_ros (deploy/install-deps.sh build)")
  return()
endif()
add_executable(objmem-bridge objmem_bridge.cc)
# ROS 1's message headers rebind std::allocator<void>, which C++20 removed.
set_target_properties(objmem-bridge PROPERTIES CXX_STANDARD 17
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(objmem-bridge PRIVATE objmem_client objmem_cloud_io
  objmem_json_mapping
  PkgConfig::ROS_BRIDGE absl::status nlohmann_json::nlohmann_json)
configure_file(package.xml ${CMAKE_CURRENT_BINARY_DIR}/package.xml COPYONLY)
configure_file(objmem_bridge.launch ${CMAKE_CURRENT_BINARY_DIR}/objmem_bridge.launch
  COPYONLY)
