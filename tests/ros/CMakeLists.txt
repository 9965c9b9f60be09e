# The ROS bridge node against a real ROS master (rosmaster --core), a real
# objmem-server and PointCloud2 messages made from the sample views.
find_program(OBJMEM_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME ros_bridge_test
  COMMAND ${OBJMEM_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bridge_test.py)
set_tests_properties(ros_bridge_test PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;OBJMEM_SERVER_BINARY=$<TARGET_FILE:objmem-server>;OBJMEM_BRIDGE=${PROJECT_BINARY_DIR}/client/ros/objmem-bridge;OBJMEM_ROS_PACKAGE=${PROJECT_BINARY_DIR}/client/ros;OBJMEM_TEST_DATA_DIR=${PROJECT_SOURCE_DIR}/tests/data;OBJMEM_RESTAURANT_DIR=${OBJMEM_SHARED_DIR}/datasets/restaurant;PYTHONDONTWRITEBYTECODE=1")
