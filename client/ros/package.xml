<?xml version="1.0"?>
<!-- The ROS package objmem, so that roslaunch finds the bridge: the build
     folder client/ros (ROS_PACKAGE_PATH=build/client/ros roslaunch objmem
     objmem_bridge.launch server:=HOST:PORT), or installed by objmem-ros as
     /usr/share/objmem, where Debian's ROS looks (roslaunch objmem
     objmem_bridge.launch server:=HOST:PORT). -->
<package format="2">
  <name>objmem</name>
  <version>0.1.0</version>
  <description>objmem's ROS bridge: a networked perceptual memory for open-ended 3D object recognition</description>
  <maintainer email="objmem@localhost">objmem</maintainer>
  <license>BSD-3-Clause</license>
</package>
