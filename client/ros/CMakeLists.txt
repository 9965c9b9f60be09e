# The ROS bridge in one command, with nothing to export: objmem-bridge finds
# the objmem Python package of this build (build/python) by itself, and this
# build folder is a ROS package (`objmem`: package.xml, the launcher as its
# node, objmem_bridge.launch with every parameter), for roslaunch.
set(OBJMEM_BRIDGE_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/objmem_bridge.py)
set(OBJMEM_BRIDGE_PYTHONPATH ${PROJECT_BINARY_DIR}/python)
configure_file(objmem-bridge.in ${CMAKE_CURRENT_BINARY_DIR}/objmem-bridge @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
    GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
configure_file(package.xml ${CMAKE_CURRENT_BINARY_DIR}/package.xml COPYONLY)
configure_file(objmem_bridge.launch ${CMAKE_CURRENT_BINARY_DIR}/objmem_bridge.launch
  COPYONLY)
